#include "gearvib/lumped/plot_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <optional>
#include <utility>

#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

namespace {

constexpr int kWidth = 1100, kHeight = 520;

/// The picture and the plot area inside it: line plots keep a wide right margin for their
/// legend, bar charts little (their labels go under the bars), heat maps room for the colour bar.
struct Frame {
  int width = kWidth, height = kHeight;
  int left = 90, right = 440, top = 50, bottom = 70;
  int w() const { return width - left - right; }
  int h() const { return height - top - bottom; }
};
const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string escape(const std::string& text) { return xml_escape(text); }

std::string number(double v) { return format("%.4g", v); }

/// About `count` round tick values spanning [lo, hi].
std::vector<double> ticks(double lo, double hi, int count) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

/// Font size that fits `text` into `width` pixels (about 0.56 em per character), at most `size`.
double fitting_font(const std::string& text, double width, double size) {
  return std::max(8.0, std::min(size, width / (0.56 * std::max<std::size_t>(1, text.size()))));
}

void header(std::ostringstream& s, const std::string& title, const Frame& f) {
  // centred on the picture, not the plot area, and shrunk to fit: a long title is never clipped
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f.width << "\" height=\"" << f.height
    << "\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << f.width / 2 << "\" y=\"28\" text-anchor=\"middle\" font-size=\""
    << number(fitting_font(title, f.width - 20, 16)) << "\">" << escape(title) << "</text>\n";
}

/// Decade ticks of a log10 axis from e0 to e1.
std::vector<double> decades(double e0, double e1) {
  std::vector<double> t;
  for (double e = std::ceil(e0); e <= e1 + 1e-9; e += std::max(1.0, std::floor((e1 - e0) / 8))) t.push_back(e);
  return t;
}

void axes(std::ostringstream& s, const Frame& f, const std::string& x_label, const std::string& y_label, double x0, double x1,
          double y0, double y1, bool log_y, bool log_x = false, bool x_ticks = true) {
  const int w = f.w(), h = f.h();
  const int kLeft = f.left, kTop = f.top, kHeight = f.height;
  s << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double t : !x_ticks ? std::vector<double>{} : log_x ? decades(x0, x1) : ticks(x0, x1, 8)) {
    const double px = kLeft + (t - x0) / (x1 - x0) * w;
    s << "<line x1=\"" << px << "\" y1=\"" << kTop << "\" x2=\"" << px << "\" y2=\"" << kTop + h
      << "\" stroke=\"#ddd\"/><text x=\"" << px << "\" y=\"" << kTop + h + 18 << "\" text-anchor=\"middle\">"
      << (log_x ? "1e" + number(t) : number(t)) << "</text>\n";
  }
  const std::vector<double> yt = log_y ? decades(y0, y1) : ticks(y0, y1, 6);
  for (double t : yt) {
    const double py = kTop + h - (t - y0) / (y1 - y0) * h;
    s << "<line x1=\"" << kLeft << "\" y1=\"" << py << "\" x2=\"" << kLeft + w << "\" y2=\"" << py
      << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 6 << "\" y=\"" << py + 4 << "\" text-anchor=\"end\">"
      << (log_y ? "1e" + number(t) : number(t)) << "</text>\n";
  }
  s << "<text x=\"" << kLeft + w / 2 << "\" y=\"" << kHeight - 25 << "\" text-anchor=\"middle\">" << escape(x_label)
    << "</text>\n<text transform=\"translate(22," << kTop + h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escape(y_label) << "</text>\n";
}

/// Viridis-like colour for t in [0, 1].
std::string colour(double t) {
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  char b[16];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", static_cast<int>(stops[i][0] + f * (stops[i + 1][0] - stops[i][0])),
                static_cast<int>(stops[i][1] + f * (stops[i + 1][1] - stops[i][1])),
                static_cast<int>(stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
  return b;
}

}  // namespace

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, bool log_y) {
  PlotOptions options;
  options.log_y = log_y;
  return line_plot_svg(title, x_label, y_label, series, options);
}

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, const PlotOptions& options) {
  const bool log_x = options.log_x, log_y = options.log_y;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  auto yv = [log_y](double v) { return log_y ? (v > 0.0 ? std::log10(v) : NAN) : v; };
  auto xv = [log_x](double v) { return log_x ? (v > 0.0 ? std::log10(v) : NAN) : v; };
  for (const auto& s : series)
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      const double y = yv(s.y(i)), x = xv(s.x(i));
      if (!std::isfinite(y) || !std::isfinite(x)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0)) y0 -= 0.5, y1 += 0.5;
  if (log_y) y0 = std::floor(y0), y1 = std::ceil(y1);
  else { const double pad = 0.05 * (y1 - y0); y0 -= pad, y1 += pad; }
  if (log_x) x0 = std::floor(x0), x1 = std::ceil(x1);
  const Frame f;
  const int kLeft = f.left, kTop = f.top, kWidth = f.width, kRight = f.right;
  std::ostringstream s;
  header(s, title, f);
  axes(s, f, x_label, y_label, x0, x1, y0, y1, log_y, log_x);
  const int w = f.w(), h = f.h();
  int legend_row = 0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& c = series[k];
    const char* colour = kColours[(c.colour >= 0 ? static_cast<std::size_t>(c.colour) : k) % 10];
    const bool markers = options.markers || !c.line;
    std::ostringstream points;
    for (Eigen::Index i = 0; i < c.x.size(); ++i) {
      const double y = yv(c.y(i)), x = xv(c.x(i));
      if (!std::isfinite(y) || !std::isfinite(x)) continue;
      const double px = kLeft + (x - x0) / (x1 - x0) * w, py = kTop + h - (y - y0) / (y1 - y0) * h;
      points << number(px) << ',' << number(py) << ' ';
      if (markers && c.square)
        s << "<rect x=\"" << number(px - 4.5) << "\" y=\"" << number(py - 4.5) << "\" width=\"9\" height=\"9\" fill=\"" << colour
          << "\"/>\n";
      else if (markers)
        s << "<circle cx=\"" << number(px) << "\" cy=\"" << number(py) << "\" r=\"4\" fill=\"" << colour << "\"/>\n";
    }
    const char* dash = c.dashed ? "\" stroke-dasharray=\"6,4" : "";
    if (c.line)
      s << "<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"" << colour << dash << "\" points=\"" << points.str() << "\"/>\n";
    if (c.label.empty()) continue;
    const int y_legend = kTop + 12 + 20 * legend_row++;
    if (c.line)
      s << "<line x1=\"" << kWidth - kRight + 15 << "\" y1=\"" << y_legend << "\" x2=\"" << kWidth - kRight + 40 << "\" y2=\""
        << y_legend << "\" stroke-width=\"2\" stroke=\"" << colour << dash << "\"/>";
    else if (c.square)
      s << "<rect x=\"" << kWidth - kRight + 23 << "\" y=\"" << y_legend - 4.5 << "\" width=\"9\" height=\"9\" fill=\"" << colour
        << "\"/>";
    else
      s << "<circle cx=\"" << kWidth - kRight + 27 << "\" cy=\"" << y_legend << "\" r=\"4\" fill=\"" << colour << "\"/>";
    // a long label shrinks to the margin instead of running off the picture
    s << "<text x=\"" << kWidth - kRight + 46 << "\" y=\"" << y_legend + 4 << "\" font-size=\""
      << number(fitting_font(c.label, kRight - 52, 13)) << "\">" << escape(c.label) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const std::vector<double>& reference_lines, const std::vector<bool>& highlight) {
  // the labels go under the bars, rotated: the bottom margin fits the longest
  std::size_t longest = 0;
  for (const auto& l : labels) longest = std::max(longest, l.size());
  Frame f;
  f.right = 30;
  const int n = static_cast<int>(values.size());
  const double slot = static_cast<double>(f.width - f.left - f.right) / std::max(n, 1);
  // labels at 60° while neighbours stay a line apart (slot · sin 60° ≥ 12 px), else upright at 90°
  const bool steep = slot < 14.0;
  const double label_font = steep ? std::max(7.0, std::min(10.0, 0.8 * slot)) : 10.0;
  const double label_depth = 0.56 * label_font * static_cast<double>(longest) * (steep ? 1.0 : std::sin(M_PI / 3)) + 12;
  f.bottom = std::max(70, static_cast<int>(label_depth) + 16);
  f.height = kHeight - 70 + f.bottom;
  const int kLeft = f.left, kTop = f.top;
  std::ostringstream s;
  header(s, title, f);
  double y0 = 0.0, y1 = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (std::isfinite(values(i))) y0 = std::min(y0, values(i)), y1 = std::max(y1, values(i));
  for (double r : reference_lines) y0 = std::min(y0, r), y1 = std::max(y1, r);
  if (!(y1 > y0)) y1 = y0 + 1.0;
  const double pad = 0.08 * (y1 - y0);
  y0 -= y0 < 0.0 ? pad : 0.0;
  y1 += pad;
  axes(s, f, "", y_label, 0.0, std::max(n, 1), y0, y1, false, false, /*x_ticks=*/false);
  const int w = f.w(), h = f.h();
  const auto py = [&](double v) { return kTop + h - (v - y0) / (y1 - y0) * h; };
  for (int i = 0; i < n; ++i) {
    const bool hot = i < static_cast<int>(highlight.size()) && highlight[static_cast<std::size_t>(i)];
    if (std::isfinite(values(i))) {
      // a bar at (or next to) 0 keeps 3 px, on the zero line's upper side, so it is seen and its colour read
      double top = py(std::max(values(i), 0.0)), bottom = py(std::min(values(i), 0.0));
      if (bottom - top < 3.0) top = std::min(top, bottom - 3.0);
      s << "<rect x=\"" << number(kLeft + slot * (i + 0.15)) << "\" y=\"" << number(top) << "\" width=\""
        << number(slot * 0.7) << "\" height=\"" << number(bottom - top) << "\" fill=\""
        << (hot ? "#d62728" : "#1f77b4") << "\"/>\n";
    } else {  // no value (no partner, not checked): a cross on the zero line, so it is not a gap
      s << "<text class=\"novalue\" x=\"" << number(kLeft + slot * (i + 0.5)) << "\" y=\"" << number(py(0.0) + 5)
        << "\" text-anchor=\"middle\" font-size=\"14\" fill=\"" << (hot ? "#d62728" : "#7f7f7f") << "\">&#215;</text>\n";
    }
    if (i < static_cast<int>(labels.size()))
      s << "<text transform=\"translate(" << number(kLeft + slot * (i + 0.5) - (steep ? 0.35 * label_font : -4)) << ","
        << kTop + h + 8 << ") rotate(" << (steep ? 90 : 60) << ")\" font-size=\"" << number(label_font) << "\">"
        << escape(labels[static_cast<std::size_t>(i)]) << "</text>\n";
  }
  for (double r : reference_lines)
    s << "<line x1=\"" << kLeft << "\" y1=\"" << number(py(r)) << "\" x2=\"" << kLeft + w << "\" y2=\""
      << number(py(r)) << "\" stroke=\"#d62728\" stroke-dasharray=\"6,4\"/>\n";
  s << "<line x1=\"" << kLeft << "\" y1=\"" << number(py(0.0)) << "\" x2=\"" << kLeft + w << "\" y2=\"" << number(py(0.0))
    << "\" stroke=\"black\"/>\n</svg>\n";
  return s.str();
}

std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values) {
  return heat_map_svg(title, x_label, y_label, value_label, x, y, values, std::nullopt);
}

std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values, const std::optional<std::pair<double, double>>& range) {
  Frame f;
  f.right = 170;  // colour bar, its ticks and its label
  const int kLeft = f.left, kTop = f.top, kWidth = f.width, kRight = f.right;
  std::ostringstream s;
  header(s, title, f);
  const double x0 = x.minCoeff(), x1 = x.maxCoeff() > x0 ? x.maxCoeff() : x0 + 1;
  const double y0 = y.minCoeff(), y1 = y.maxCoeff() > y0 ? y.maxCoeff() : y0 + 1;
  const double lo = range ? range->first : values.minCoeff();
  const double hi = range ? range->second : values.maxCoeff() > lo ? values.maxCoeff() : lo + 1;
  const int w = f.w(), h = f.h();
  // Cells are drawn at most 100 × 100 (nearest grid point), so a 361 × 361 map stays < 1 MB;
  // the CSV holds every point.
  const int nx = std::min<int>(100, static_cast<int>(x.size())), ny = std::min<int>(100, static_cast<int>(y.size()));
  const double cw = static_cast<double>(w) / nx, ch = static_cast<double>(h) / ny;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int ci = static_cast<int>(std::lround(i * (x.size() - 1.0) / std::max(1, nx - 1)));
      const int cj = static_cast<int>(std::lround(j * (y.size() - 1.0) / std::max(1, ny - 1)));
      s << "<rect x=\"" << number(kLeft + i * cw) << "\" y=\"" << number(kTop + h - (j + 1) * ch) << "\" width=\""
        << number(cw + 0.6) << "\" height=\"" << number(ch + 0.6) << "\" fill=\""
        << colour((values(cj, ci) - lo) / (hi - lo)) << "\"/>\n";
    }
  axes(s, f, x_label, y_label, x0, x1, y0, y1, false);
  const int bx = kWidth - kRight + 30;
  for (int k = 0; k < 100; ++k)
    s << "<rect x=\"" << bx << "\" y=\"" << number(kTop + h - (k + 1) * h / 100.0) << "\" width=\"20\" height=\""
      << number(h / 100.0 + 0.6) << "\" fill=\"" << colour(k / 99.0) << "\"/>\n";
  std::size_t widest = 0;
  for (double t : ticks(lo, hi, 6)) {
    s << "<text x=\"" << bx + 26 << "\" y=\"" << number(kTop + h - (t - lo) / (hi - lo) * h + 4) << "\">" << number(t)
      << "</text>\n";
    widest = std::max(widest, number(t).size());
  }
  // the label right beside the tick values
  s << "<text transform=\"translate(" << bx + 26 + 8 * static_cast<int>(widest) + 18 << "," << kTop + h / 2
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"" << number(fitting_font(value_label, h, 13)) << "\">"
    << escape(value_label) << "</text>\n</svg>\n";
  return s.str();
}

std::string stack_svg(const std::vector<std::string>& pictures) {
  if (pictures.size() == 1) return pictures.front();
  const auto attribute = [](const std::string& svg, const std::string& name) {
    const std::size_t tag = svg.find("<svg"), end = svg.find('>', tag);
    const std::size_t at = svg.find(" " + name + "=\"", tag);
    if (tag == std::string::npos || at == std::string::npos || at > end) return 0.0;
    return std::stod(svg.substr(at + name.size() + 3));
  };
  double width = 0.0, height = 0.0;
  std::ostringstream body;
  for (const std::string& svg : pictures) {
    body << "<g transform=\"translate(0," << number(height) << ")\">\n" << svg << "</g>\n";
    width = std::max(width, attribute(svg, "width"));
    height += attribute(svg, "height");
  }
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(width) + "\" height=\"" + number(height) + "\">\n" +
         body.str() + "</svg>\n";
}

Table series_table(const std::string& x_column, const Eigen::VectorXd& x, const std::vector<Series>& series) {
  Table t;
  t.header.push_back(x_column);
  for (const auto& s : series) {
    if (s.y.size() != x.size()) throw std::invalid_argument("series_table: '" + s.label + "' has another length than x");
    t.header.push_back(s.label);
  }
  for (Eigen::Index p = 0; p < x.size(); ++p) {
    std::vector<std::string> row{format_number(x(p))};
    for (const auto& s : series) row.push_back(format_number(s.y(p)));
    t.rows.push_back(std::move(row));
  }
  return t;
}

Table matrix_table(const std::vector<std::string>& columns, const Eigen::MatrixXd& values) {
  Table t;
  t.header = columns;
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    std::vector<std::string> row;
    for (Eigen::Index c = 0; c < values.cols(); ++c) row.push_back(format_number(values(r, c)));
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace gearvib::io
