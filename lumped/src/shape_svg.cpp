#include "gearvib/lumped/shape_svg.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr int kCircle = 36, kSpokes = 8, kSpokePoints = 5, kGeneratorPoints = 12;
constexpr double kPi = 3.14159265358979323846;
constexpr double kAmplitude = 0.08;  ///< largest displacement drawn, share of the scene's size
constexpr int kWidth = 1100, kPanelWidth = 520, kPanelHeight = 270, kGap = 20;

Eigen::Vector3d radial(double x, double r, double angle) { return {x, r * std::cos(angle), r * std::sin(angle)}; }

std::vector<Eigen::Vector3d> circle(double x, double r) {
  std::vector<Eigen::Vector3d> c;
  for (int k = 0; k <= kCircle; ++k) c.push_back(radial(x, r, 2.0 * kPi * k / kCircle));
  return c;
}

/// The two views: end (Y right, Z up) and side (X right, Y up); screen y grows downwards.
Eigen::Vector2d project(const Eigen::Vector3d& p, int view) {
  return view == 0 ? Eigen::Vector2d(p.y(), -p.z()) : Eigen::Vector2d(p.x(), -p.y());
}

}  // namespace

std::vector<std::vector<Eigen::Vector3d>> cylinder_outline(const Eigen::Vector3d& start, double length,
                                                           double outer, double inner, bool shaft) {
  std::vector<std::vector<Eigen::Vector3d>> curves;
  const auto at = [&](std::vector<Eigen::Vector3d> c) {
    for (auto& p : c) p += Eigen::Vector3d(0.0, start.y(), start.z());
    curves.push_back(std::move(c));
  };
  for (const double x : {start.x(), start.x() + length}) {
    at(circle(x, outer));
    if (inner > 0.0) at(circle(x, inner));
  }
  for (int s = 0; s < kSpokes; ++s) {
    const double angle = 2.0 * kPi * s / kSpokes;
    if (shaft) {
      std::vector<Eigen::Vector3d> g;
      for (int k = 0; k < kGeneratorPoints; ++k)
        g.push_back(radial(start.x() + length * k / (kGeneratorPoints - 1), outer, angle));
      at(g);
      continue;
    }
    std::vector<Eigen::Vector3d> spoke;
    for (int k = 0; k < kSpokePoints; ++k)
      spoke.push_back(radial(start.x() + length, inner + (outer - inner) * k / (kSpokePoints - 1), angle));
    at(spoke);
  }
  return curves;
}

std::vector<std::vector<Eigen::Vector3d>> train_outline(const lumped::GearTrain& train, std::vector<int>& owner) {
  std::vector<std::vector<Eigen::Vector3d>> curves;
  owner.clear();
  const auto add = [&](std::vector<std::vector<Eigen::Vector3d>> c, int body) {
    for (auto& curve : c) {
      curves.push_back(std::move(curve));
      owner.push_back(body);
    }
  };
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const lumped::Body& body = train.bodies[b];
    add(cylinder_outline(body.centre - Eigen::Vector3d(0.5 * body.face_width, 0, 0), body.face_width, body.outer_radius,
                         body.inner_radius, false),
        static_cast<int>(b));
  }
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    const Eigen::Vector3d a = train.bodies[2 * i + 1].centre, b = train.bodies[2 * i + 2].centre;
    add(cylinder_outline(a, b.x() - a.x(), train.shafts[i].outer_radius, train.shafts[i].inner_radius, true),
        static_cast<int>(train.bodies.size() + i));
  }
  return curves;
}

std::vector<std::string> outline_part_names(const lumped::GearTrain& train) {
  std::vector<std::string> names;
  for (const auto& b : train.bodies) names.push_back(b.name);
  for (std::size_t i = 0; i < train.shafts.size(); ++i) names.push_back("countershaft" + std::to_string(i + 1));
  return names;
}

Eigen::Vector3d lumped_displacement(const lumped::GearTrain& train, const lumped::System& system, const Eigen::VectorXd& full,
                                    int owner, const Eigen::Vector3d& p) {
  const auto rigid = [&](std::size_t b) -> Eigen::Vector3d {
    const int o = system.body_offset[b];
    const Eigen::Vector3d u = full.segment<3>(o), theta = full.segment<3>(o + 3);
    return u + theta.cross(p - train.bodies[b].centre);
  };
  const auto body = static_cast<std::size_t>(owner);
  if (body < train.bodies.size()) return rigid(body);
  const std::size_t i = body - train.bodies.size();
  const Eigen::Vector3d a = train.bodies[2 * i + 1].centre, b = train.bodies[2 * i + 2].centre;
  const double s = std::clamp((p.x() - a.x()) / (b.x() - a.x()), 0.0, 1.0);
  return (1.0 - s) * rigid(2 * i + 1) + s * rigid(2 * i + 2);
}

std::vector<Wire> lumped_wires(const lumped::GearTrain& train, const lumped::System& system, const Eigen::VectorXd& full) {
  std::vector<int> owner;
  const auto curves = train_outline(train, owner);
  std::vector<Wire> wires;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    Wire w;
    w.points = curves[c];
    w.colour = owner[c];
    for (const auto& p : w.points) w.displacement.push_back(lumped_displacement(train, system, full, owner[c], p));
    wires.push_back(std::move(w));
  }
  return wires;
}

std::string shape_svg(const std::string& title, const std::vector<std::string>& note_lines, const std::vector<ShapeRow>& rows) {
  // notes wrapped at words to fit the width
  std::vector<std::string> notes;
  for (const std::string& note : note_lines) {
    std::string line;
    std::istringstream words(note);
    for (std::string word; words >> word;) {
      if (!line.empty() && line.size() + 1 + word.size() > 150) notes.push_back(line), line.clear();
      line += (line.empty() ? "" : " ") + word;
    }
    if (!line.empty()) notes.push_back(line);
  }
  // common axes per view from the undeformed outlines of every row
  Eigen::Vector2d lo[2], hi[2];
  Eigen::Vector3d lo3 = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi3 = -lo3;
  for (int v = 0; v < 2; ++v) lo[v] = hi[v] = Eigen::Vector2d::Zero();
  bool any = false;
  for (const ShapeRow& row : rows)
    for (const Wire& w : row.wires)
      for (const auto& p : w.points) {
        lo3 = lo3.cwiseMin(p);
        hi3 = hi3.cwiseMax(p);
        for (int v = 0; v < 2; ++v) {
          const Eigen::Vector2d q = project(p, v);
          lo[v] = any ? lo[v].cwiseMin(q) : q;
          hi[v] = any ? hi[v].cwiseMax(q) : q;
        }
        any = true;
      }
  const double size = any ? (hi3 - lo3).maxCoeff() : 1.0;
  const int header = 44 + 18 * static_cast<int>(notes.size());
  // each row: its label, the two views, then its legend wrapped into lines
  const auto legend_width = [](const std::string& text) { return 28.0 + 7.2 * static_cast<double>(text.size()); };
  std::vector<int> row_top{header};
  for (const ShapeRow& row : rows) {
    int lines = row.legend.empty() ? 0 : 1;
    double x = 30;
    for (const auto& entry : row.legend) {
      if (x > 30 && x + legend_width(entry.second) > kWidth - 10) ++lines, x = 30;
      x += legend_width(entry.second);
    }
    row_top.push_back(row_top.back() + 24 + kPanelHeight + 8 + 18 * lines);
  }
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << row_top.back() + 10
    << "\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << kWidth / 2 << "\" y=\"26\" text-anchor=\"middle\" font-size=\"16\">" << xml_escape(title) << "</text>\n";
  for (std::size_t k = 0; k < notes.size(); ++k)
    s << "<text x=\"" << kWidth / 2 << "\" y=\"" << 46 + 18 * static_cast<int>(k) << "\" text-anchor=\"middle\">"
      << xml_escape(notes[k]) << "</text>\n";
  const double pad = (kAmplitude + 0.04) * size;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ShapeRow& row = rows[r];
    const int top = row_top[r];
    double largest = 0.0;
    for (const Wire& w : row.wires)
      for (const auto& d : w.displacement) largest = std::max(largest, d.norm());
    const double amplify = largest > 0.0 ? kAmplitude * size / largest : 0.0;
    s << "<text x=\"30\" y=\"" << top + 16 << "\" font-weight=\"bold\">" << xml_escape(row.label) << "</text>\n";
    for (int v = 0; v < 2; ++v) {
      const int x0 = 30 + v * (kPanelWidth + kGap), y0 = top + 24;
      const Eigen::Vector2d span = (hi[v] - lo[v]).array() + 2.0 * pad;
      // a side view of a short shaft line is a sliver at equal scales: stretch x (an affine
      // map, so displacements stay true to each other) until it fills 60 % of the panel
      double stretch = 1.0;
      if (v == 1) {
        const double wanted = 0.6 * (kPanelWidth - 20) / (kPanelHeight - 20) * span.y() / span.x();
        if (wanted > 1.5) stretch = std::min(20.0, std::round(wanted));
      }
      const double scale = std::min((kPanelWidth - 20) / (stretch * span.x()), (kPanelHeight - 20) / span.y());
      const Eigen::Vector2d centre = 0.5 * (lo[v] + hi[v]);
      const auto screen = [&](const Eigen::Vector2d& q) {
        return Eigen::Vector2d(x0 + kPanelWidth / 2.0 + stretch * scale * (q.x() - centre.x()),
                               y0 + kPanelHeight / 2.0 + scale * (q.y() - centre.y()));
      };
      const std::string name = v == 0 ? "end view (looking along -x): y right, z up"
                                      : std::string("side view: x right") + (stretch > 1.0 ? format(" (stretched x%.0f)", stretch) : "") + ", y up";
      s << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << kPanelWidth << "\" height=\"" << kPanelHeight
        << "\" fill=\"none\" stroke=\"#ddd\"/>\n<text x=\"" << x0 + 6 << "\" y=\"" << y0 + 16 << "\" fill=\"#666\">"
        << name << "</text>\n";
      for (const bool deformed : {false, true})
        for (const Wire& w : row.wires) {
          s << "<polyline fill=\"none\" stroke=\"" << (deformed ? kColours[w.colour % 10] : "#c8c8c8")
            << "\" stroke-width=\"" << (deformed ? "1.3" : "0.8") << "\" points=\"";
          for (std::size_t k = 0; k < w.points.size(); ++k) {
            const Eigen::Vector3d p = deformed ? Eigen::Vector3d(w.points[k] + amplify * w.displacement[k]) : w.points[k];
            const Eigen::Vector2d q = screen(project(p, v));
            s << format("%.0f,", q.x()) << format("%.0f ", q.y());
          }
          s << "\"/>\n";
        }
      // a vertical scale bar of a round length near a fifth of the panel
      const double target = 0.2 * (kPanelHeight - 20) / scale;
      double bar = std::pow(10.0, std::floor(std::log10(target)));
      for (const double m : {2.0, 5.0})
        if (m * std::pow(10.0, std::floor(std::log10(target))) <= target) bar = m * std::pow(10.0, std::floor(std::log10(target)));
      const double bx = x0 + kPanelWidth - 14, by = y0 + kPanelHeight - 10;
      s << "<line x1=\"" << bx << "\" y1=\"" << by << "\" x2=\"" << bx << "\" y2=\"" << by - bar * scale
        << "\" stroke=\"black\" stroke-width=\"2\"/><text x=\"" << bx - 5 << "\" y=\"" << by - 0.5 * bar * scale + 4
        << "\" text-anchor=\"end\" font-size=\"11\">" << format("%g mm", 1000.0 * bar) << "</text>\n";
    }
    double x = 30;
    int y = top + 24 + kPanelHeight + 20;
    for (const auto& [colour, text] : row.legend) {
      if (x > 30 && x + legend_width(text) > kWidth - 10) x = 30, y += 18;
      s << "<rect x=\"" << x << "\" y=\"" << y - 10 << "\" width=\"12\" height=\"12\" fill=\"" << kColours[colour % 10]
        << "\"/><text x=\"" << x + 16 << "\" y=\"" << y << "\">" << xml_escape(text) << "</text>\n";
      x += legend_width(text);
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace gearvib::io
