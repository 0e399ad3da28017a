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

/// Tick labels with just the digits that tell neighbours apart (22.4905, 22.491, not 22.49 twice).
std::vector<std::string> tick_labels(const std::vector<double>& t) {
  int digits = 4;
  if (t.size() > 1) {
    double largest = 0.0;
    for (double v : t) largest = std::max(largest, std::abs(v));
    const double step = std::abs(t[1] - t[0]);
    if (step > 0.0 && largest > 0.0) {
      // down to the step's digit; below 1e6 at least every digit before the point (300, not 3e+02)
      const int lead = static_cast<int>(std::floor(std::log10(largest))), last = static_cast<int>(std::floor(std::log10(step)));
      digits = std::clamp(lead - (largest < 1e6 ? std::min(last, 0) : last) + 1, 1, 12);
    }
  }
  std::vector<std::string> labels;
  const std::string spec = "%." + std::to_string(digits) + "g";
  for (double v : t) labels.push_back(format(spec.c_str(), v));
  return labels;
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

/// How axes() ticks: about this many ticks along x and y; grid lines across the plot, or short
/// marks outside it (a heat map's cells carry their values).
struct Ticks {
  int x = 8, y = 6;
  bool grid = true;
};

void axes(std::ostringstream& s, const Frame& f, const std::string& x_label, const std::string& y_label, double x0, double x1,
          double y0, double y1, bool log_y, bool log_x = false, bool x_ticks = true, const Ticks& tick = {}) {
  const int w = f.w(), h = f.h();
  const int kLeft = f.left, kTop = f.top, kHeight = f.height;
  s << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  const std::vector<double> xt = !x_ticks ? std::vector<double>{} : log_x ? decades(x0, x1) : ticks(x0, x1, tick.x);
  const std::vector<std::string> xl = tick_labels(xt);
  for (std::size_t i = 0; i < xt.size(); ++i) {
    const double px = kLeft + (xt[i] - x0) / (x1 - x0) * w;
    s << "<line x1=\"" << px << "\" y1=\"" << (tick.grid ? kTop : kTop + h) << "\" x2=\"" << px << "\" y2=\"" << kTop + h + (tick.grid ? 0 : 5)
      << "\" stroke=\"" << (tick.grid ? "#ddd" : "black") << "\"/><text x=\"" << px << "\" y=\"" << kTop + h + 18
      << "\" text-anchor=\"middle\">" << (log_x ? "1e" + number(xt[i]) : xl[i]) << "</text>\n";
  }
  const std::vector<double> yt = log_y ? decades(y0, y1) : ticks(y0, y1, tick.y);
  const std::vector<std::string> yl = tick_labels(yt);
  for (std::size_t i = 0; i < yt.size(); ++i) {
    const double py = kTop + h - (yt[i] - y0) / (y1 - y0) * h;
    s << "<line x1=\"" << (tick.grid ? kLeft : kLeft - 5) << "\" y1=\"" << py << "\" x2=\"" << (tick.grid ? kLeft + w : kLeft)
      << "\" y2=\"" << py << "\" stroke=\"" << (tick.grid ? "#ddd" : "black") << "\"/><text x=\"" << kLeft - 7 << "\" y=\""
      << py + 4 << "\" text-anchor=\"end\">" << (log_y ? "1e" + number(yt[i]) : yl[i]) << "</text>\n";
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
  // the legend's margin as wide as its longest label (13 px font, 0.56 em a character)
  std::size_t longest = std::max(options.marks_legend.size(), options.legend_chars);
  for (const auto& c : series) longest = std::max(longest, c.label.size());
  Frame f;
  f.right = longest == 0 ? 40 : std::clamp(static_cast<int>(60 + 7.3 * static_cast<double>(longest)), 160, 440);
  const int kLeft = f.left, kTop = f.top, kWidth = f.width, kRight = f.right;
  std::ostringstream s;
  header(s, title, f);
  axes(s, f, x_label, y_label, x0, x1, y0, y1, log_y, log_x);
  const int w = f.w(), h = f.h();
  const auto px_of = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * w; };
  const auto py_of = [&](double y) { return kTop + h - (y - y0) / (y1 - y0) * h; };
  // the marks under the curves: a dashed grey line each, its label reading down from the top
  double last_label = -INFINITY;
  for (const Mark& m : options.marks) {
    const double x = xv(m.x);
    if (!std::isfinite(x) || x < x0 || x > x1) continue;
    const double px = px_of(x);
    s << "<line class=\"mark\" x1=\"" << number(px) << "\" y1=\"" << kTop << "\" x2=\"" << number(px) << "\" y2=\"" << kTop + h
      << "\" stroke=\"#888\" stroke-dasharray=\"2,3\"/>\n";
    if (m.label.empty() || px - last_label < 12.0) continue;
    last_label = px;
    s << "<text transform=\"translate(" << number(px + 3) << "," << kTop + 4 << ") rotate(90)\" font-size=\"10\" fill=\"#555\">"
      << escape(m.label) << "</text>\n";
  }
  int legend_row = 0;
  const auto legend_text = [&](const std::string& label, int y_legend) {
    // a long label shrinks to the margin instead of running off the picture
    s << "<text x=\"" << kWidth - kRight + 46 << "\" y=\"" << y_legend + 4 << "\" font-size=\""
      << number(fitting_font(label, kRight - 52, 13)) << "\">" << escape(label) << "</text>\n";
  };
  if (!options.marks_legend.empty() && !options.marks.empty()) {
    const int y_legend = kTop + 12 + 20 * legend_row++;
    s << "<line x1=\"" << kWidth - kRight + 15 << "\" y1=\"" << y_legend << "\" x2=\"" << kWidth - kRight + 40 << "\" y2=\""
      << y_legend << "\" stroke=\"#888\" stroke-dasharray=\"2,3\"/>";
    legend_text(options.marks_legend, y_legend);
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& c = series[k];
    const char* colour = kColours[(c.colour >= 0 ? static_cast<std::size_t>(c.colour) : k) % 10];
    const bool markers = options.markers || !c.line;
    std::ostringstream points;
    double end_x = NAN, end_y = NAN;
    for (Eigen::Index i = 0; i < c.x.size(); ++i) {
      const double y = yv(c.y(i)), x = xv(c.x(i));
      if (!std::isfinite(y) || !std::isfinite(x)) continue;
      const double px = px_of(x), py = py_of(y);
      end_x = px, end_y = py;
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
    if (!c.end_label.empty() && std::isfinite(end_x)) {
      // inside the plot, ending at the curve's end: above it at the right edge, else below-left of it
      const bool at_right = end_x >= kLeft + w - 1.0;
      s << "<text class=\"end\" x=\"" << number(end_x - (at_right ? 4 : 6)) << "\" y=\""
        << number(std::clamp(end_y + (at_right ? -5.0 : 12.0), kTop + 11.0, kTop + h - 3.0))
        << "\" text-anchor=\"end\" font-size=\"11\" fill=\"" << colour << "\">" << escape(c.end_label) << "</text>\n";
    }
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
    legend_text(c.label, y_legend);
  }
  s << "</svg>\n";
  return s.str();
}

std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const std::vector<double>& reference_lines, const std::vector<bool>& highlight) {
  BarChartOptions options;
  options.reference_lines = reference_lines;
  options.highlight = highlight;
  return bar_chart_svg(title, y_label, labels, values, options);
}

std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const BarChartOptions& options) {
  const auto& highlight = options.highlight;
  // the labels go under the bars, rotated: the bottom margin fits the longest
  std::size_t longest = 0;
  for (const auto& l : labels) longest = std::max(longest, l.size());
  Frame f;
  f.right = 30;
  const int n = static_cast<int>(values.size());
  // a bar is at most 60 px wide: few bars make a narrower picture (centred in it), not a screen-wide bar
  constexpr double kMaxSlot = 60.0;
  const double slot = std::min(kMaxSlot, static_cast<double>(f.w()) / std::max(n, 1));
  if (n * slot < f.w()) f.width = std::max(480, f.left + f.right + static_cast<int>(std::ceil(n * slot)));
  const double x_start = f.left + 0.5 * (f.w() - n * slot);
  // labels at 60° while neighbours stay a line apart (slot · sin 60° ≥ 12 px), else upright at 90°
  const bool steep = slot < 14.0;
  const double label_font = steep ? std::max(7.0, std::min(10.0, 0.8 * slot)) : 10.0;
  const double label_depth = 0.56 * label_font * static_cast<double>(longest) * (steep ? 1.0 : std::sin(M_PI / 3)) + 12;
  f.bottom = std::max(70, static_cast<int>(label_depth) + 16);
  f.height = kHeight - 70 + f.bottom;
  if (!steep) {  // a 60° label reaches right of its bar by cos 60° of its length: the picture widens to hold the last
    double reach = 0.0;
    for (int i = 0; i < n && i < static_cast<int>(labels.size()); ++i)
      reach = std::max(reach, x_start + slot * (i + 0.5) + 4 + 0.5 * 0.56 * label_font * labels[static_cast<std::size_t>(i)].size());
    const int wider = static_cast<int>(std::ceil(reach)) + 8 - f.width;
    if (wider > 0) f.width += wider, f.right += wider;  // the plot area stays where it is
  }
  const int kLeft = f.left, kTop = f.top;
  std::ostringstream s;
  header(s, title, f);
  const double clip = options.clip && *options.clip > 0.0 ? *options.clip : INFINITY;
  double y0 = 0.0, y1 = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (std::isfinite(values(i))) y0 = std::min(y0, std::max(values(i), -clip)), y1 = std::max(y1, std::min(values(i), clip));
  for (double r : options.reference_lines) y0 = std::min(y0, r), y1 = std::max(y1, r);
  if (!(y1 > y0)) y1 = y0 + 1.0;
  const double pad = 0.08 * (y1 - y0);
  y0 -= y0 < 0.0 ? pad : 0.0;
  y1 += pad;
  axes(s, f, "", y_label, 0.0, std::max(n, 1), y0, y1, false, false, /*x_ticks=*/false);
  const int w = f.w(), h = f.h();
  const auto py = [&](double v) { return kTop + h - (v - y0) / (y1 - y0) * h; };
  for (int i = 0; i < n; ++i) {
    const bool hot = i < static_cast<int>(highlight.size()) && highlight[static_cast<std::size_t>(i)];
    const double x = x_start + slot * (i + 0.15), width = slot * 0.7;
    if (std::isfinite(values(i))) {
      const double v = std::clamp(values(i), -clip, clip);
      // a bar at (or next to) 0 keeps 3 px, on the zero line's upper side, so it is seen and its colour read
      double top = py(std::max(v, 0.0)), bottom = py(std::min(v, 0.0));
      if (bottom - top < 3.0) top = std::min(top, bottom - 3.0);
      s << "<rect x=\"" << number(x) << "\" y=\"" << number(top) << "\" width=\"" << number(width) << "\" height=\""
        << number(bottom - top) << "\" fill=\"" << (hot ? "#d62728" : "#1f77b4") << "\"/>\n";
      if (v != values(i)) {  // clipped: a white break near the bar's end, its value beyond it
        const double end = v > 0.0 ? top : bottom, gap = v > 0.0 ? 14.0 : -14.0;
        s << "<polyline class=\"break\" fill=\"none\" stroke=\"white\" stroke-width=\"3\" points=\"" << number(x - 1) << ","
          << number(end + gap) << " " << number(x + width / 3) << "," << number(end + gap - 4) << " "
          << number(x + 2 * width / 3) << "," << number(end + gap + 2) << " " << number(x + width + 1) << ","
          << number(end + gap - 2) << "\"/>\n<text class=\"clipped\" x=\"" << number(x + width / 2) << "\" y=\""
          << number(v > 0.0 ? end - 4 : end + 12) << "\" text-anchor=\"middle\" font-size=\"10\">" << format("%+.3g", values(i))
          << "</text>\n";
      }
    } else {  // no value (no partner, not checked): a cross on the zero line, so it is not a gap
      s << "<text class=\"novalue\" x=\"" << number(x_start + slot * (i + 0.5)) << "\" y=\"" << number(py(0.0) + 5)
        << "\" text-anchor=\"middle\" font-size=\"14\" fill=\"" << (hot ? "#d62728" : "#7f7f7f") << "\">&#215;</text>\n";
    }
    if (i < static_cast<int>(labels.size()))
      s << "<text transform=\"translate(" << number(x_start + slot * (i + 0.5) - (steep ? 0.35 * label_font : -4)) << ","
        << kTop + h + 8 << ") rotate(" << (steep ? 90 : 60) << ")\" font-size=\"" << number(label_font) << "\">"
        << escape(labels[static_cast<std::size_t>(i)]) << "</text>\n";
  }
  for (double r : options.reference_lines)
    s << "<line x1=\"" << kLeft << "\" y1=\"" << number(py(r)) << "\" x2=\"" << kLeft + w << "\" y2=\""
      << number(py(r)) << "\" stroke=\"#d62728\" stroke-dasharray=\"6,4\"/>\n";
  s << "<line x1=\"" << kLeft << "\" y1=\"" << number(py(0.0)) << "\" x2=\"" << kLeft + w << "\" y2=\"" << number(py(0.0))
    << "\" stroke=\"black\"/>\n</svg>\n";
  return s.str();
}

std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values, const HeatMapOptions& options) {
  Frame f;
  f.right = 170;  // colour bar, its ticks and its label
  const int kLeft = f.left, kTop = f.top, kWidth = f.width, kRight = f.right;
  std::ostringstream s;
  header(s, title, f);
  const auto& range = options.range;
  const double lo = range ? range->first : values.minCoeff();
  const double hi = range ? range->second : values.maxCoeff() > lo ? values.maxCoeff() : lo + 1;
  const int w = f.w(), h = f.h();
  // Cells are drawn at most 100 × 100 (nearest grid point), so a 361 × 361 map stays < 1 MB;
  // the CSV holds every point.
  const int nx = std::min<int>(100, static_cast<int>(x.size())), ny = std::min<int>(100, static_cast<int>(y.size()));
  const double cw = static_cast<double>(w) / nx, ch = static_cast<double>(h) / ny;
  // the axes reach half a cell beyond the first and last grid values: cell i is centred on its value
  const double dx = nx > 1 ? (x.maxCoeff() - x.minCoeff()) / (nx - 1) : 1.0, dy = ny > 1 ? (y.maxCoeff() - y.minCoeff()) / (ny - 1) : 1.0;
  const double x0 = x.minCoeff() - 0.5 * (dx > 0 ? dx : 1.0), x1 = x.maxCoeff() + 0.5 * (dx > 0 ? dx : 1.0);
  const double y0 = y.minCoeff() - 0.5 * (dy > 0 ? dy : 1.0), y1 = y.maxCoeff() + 0.5 * (dy > 0 ? dy : 1.0);
  const auto grid_index = [](int i, Eigen::Index size, int drawn) {
    return static_cast<int>(std::lround(i * (size - 1.0) / std::max(1, drawn - 1)));
  };
  const bool write_values = options.cell_values && cw >= 30.0 && ch >= 14.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double v = values(grid_index(j, y.size(), ny), grid_index(i, x.size(), nx)), t = (v - lo) / (hi - lo);
      s << "<rect x=\"" << number(kLeft + i * cw) << "\" y=\"" << number(kTop + h - (j + 1) * ch) << "\" width=\""
        << number(cw + 0.6) << "\" height=\"" << number(ch + 0.6) << "\" fill=\"" << colour(t) << "\"/>\n";
      if (write_values)  // white on the dark half of the scale, black on the light
        s << "<text class=\"cell\" x=\"" << number(kLeft + (i + 0.5) * cw) << "\" y=\"" << number(kTop + h - (j + 0.5) * ch + 4)
          << "\" text-anchor=\"middle\" font-size=\"" << number(std::min(11.0, 0.6 * ch)) << "\" fill=\""
          << (t < 0.55 ? "white" : "black") << "\">" << format("%.2f", v) << "</text>\n";
    }
  for (const auto& [row, column] : options.marks) {
    if (row < 0 || row >= y.size() || column < 0 || column >= x.size()) continue;
    // the drawn cell nearest the grid point
    const long i = std::lround(column * (nx - 1.0) / std::max<Eigen::Index>(1, x.size() - 1));
    const long j = std::lround(row * (ny - 1.0) / std::max<Eigen::Index>(1, y.size() - 1));
    s << "<rect class=\"mark\" x=\"" << number(kLeft + i * cw + 1.5) << "\" y=\"" << number(kTop + h - (j + 1) * ch + 1.5)
      << "\" width=\"" << number(std::max(1.0, cw - 3)) << "\" height=\"" << number(std::max(1.0, ch - 3))
      << "\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"3\"/>\n";
  }
  // a tick for every cell while they are few (mode numbers 6, 7, 8), else about 16 and 12
  Ticks tick;
  tick.x = std::clamp(nx, 2, 16), tick.y = std::clamp(ny, 2, 12), tick.grid = false;
  axes(s, f, x_label, y_label, x0, x1, y0, y1, false, false, true, tick);
  const int bx = kWidth - kRight + 30;
  for (int k = 0; k < 100; ++k)
    s << "<rect x=\"" << bx << "\" y=\"" << number(kTop + h - (k + 1) * h / 100.0) << "\" width=\"20\" height=\""
      << number(h / 100.0 + 0.6) << "\" fill=\"" << colour(k / 99.0) << "\"/>\n";
  std::size_t widest = 0;
  const std::vector<double> bar_ticks = ticks(lo, hi, 6);
  const std::vector<std::string> bar_labels = tick_labels(bar_ticks);
  for (std::size_t i = 0; i < bar_ticks.size(); ++i) {
    s << "<text x=\"" << bx + 26 << "\" y=\"" << number(kTop + h - (bar_ticks[i] - lo) / (hi - lo) * h + 4) << "\">"
      << bar_labels[i] << "</text>\n";
    widest = std::max(widest, bar_labels[i].size());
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
