#include "gearvib/studies/convergence_report.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/lumped/plot_svg.hpp"

namespace gearvib::studies {

namespace {

std::string g(double v) { return io::format("%.6g", v); }
/// A relative error as a percentage with 3 decimals; "-" for NaN.
std::string pct(double v) { return std::isnan(v) ? "-" : io::format("%+.3f %%", 100.0 * v); }
/// A time in seconds, 3 significant digits.
std::string sec(double v) { return io::format("%.3g", v); }

/// Appends (x, max(y, 1e-12)) to a log-log series (an exact zero would drop off the plot).
void add_point(io::Series& s, double x, double y) {
  s.x.conservativeResize(s.x.size() + 1);
  s.y.conservativeResize(s.y.size() + 1);
  s.x(s.x.size() - 1) = x;
  s.y(s.y.size() - 1) = std::max(y, 1e-12);
}

/// The largest |error| over the measured modes with a partner, and how many have none.
std::pair<double, int> worst(const Convergence& c, const std::vector<double>& hz) {
  double w = 0.0;
  int unmatched = 0;
  for (int i = 0; i < c.modes; ++i) {
    if (std::isnan(hz[static_cast<std::size_t>(i)])) ++unmatched;
    else w = std::max(w, std::abs(c.relative_error(hz[static_cast<std::size_t>(i)], i)));
  }
  return {w, unmatched};
}

std::vector<double> run_hz(const Convergence& c, const ConvergenceRun& r) {
  std::vector<double> hz;
  for (int i = 0; i < c.modes; ++i) hz.push_back(r.frequency_hz(i));
  return hz;
}

io::PlotOptions log_log() {
  io::PlotOptions po;
  po.log_x = po.log_y = po.markers = true;
  return po;
}

}  // namespace

std::string convergence_csv(const Convergence& c) {
  io::Table t;
  t.header = {"model", "order", "element_size_m", "representative_size_m", "cells", "coordinates", "seconds", "peak_rss_mb",
              "mode", "frequency_hz", "weighted_mac", "limit_hz", "relative_error"};
  for (const ConvergenceRun& r : c.runs)
    for (int i = 0; i < c.modes; ++i) {
      const double f = r.frequency_hz(i);
      t.rows.push_back({"fem", std::to_string(r.order), g(r.h), g(r.h_rep), std::to_string(r.cells), std::to_string(r.dofs),
                        g(r.seconds), g(r.peak_mb), std::to_string(c.mode_number(i)), g(f), g(r.match_mac[static_cast<std::size_t>(i)]),
                        g(c.limits[static_cast<std::size_t>(i)].limit), g(c.relative_error(f, i))});
    }
  if (c.lumped)
    for (int i = 0; i < c.modes; ++i) {
      const double lh = c.lumped->hz[static_cast<std::size_t>(i)];
      if (std::isnan(lh)) continue;
      t.rows.push_back({"lumped", "", "", "", "", std::to_string(c.lumped->coordinates), g(c.lumped->seconds), "",
                        std::to_string(c.mode_number(i)), g(lh), g(c.lumped->mac[static_cast<std::size_t>(i)]),
                        g(c.limits[static_cast<std::size_t>(i)].limit), g(c.relative_error(lh, i))});
    }
  return t.csv();
}

std::string convergence_json(const Convergence& c) {
  auto j = nlohmann::ordered_json::object();
  j["scene"] = c.source;
  j["modes"] = c.modes;
  j["mac_floor"] = c.pairing.mac_floor;
  auto limits = nlohmann::ordered_json::array();
  for (int i = 0; i < c.modes; ++i) {
    const auto& l = c.limits[static_cast<std::size_t>(i)];
    limits.push_back({{"mode", c.mode_number(i)}, {"flexible_mode", i + 1}, {"limit_hz", l.limit}, {"uncertainty_hz", l.uncertainty}, {"order", l.order},
                      {"observed", l.observed}, {"note", c.limit_notes[static_cast<std::size_t>(i)]}});
  }
  j["limits"] = limits;
  j["extrapolation_warnings"] = c.warnings;
  auto runs = nlohmann::ordered_json::array();
  for (const ConvergenceRun& r : c.runs) {
    const std::vector<double> hz = run_hz(c, r);
    std::vector<double> err;
    for (int i = 0; i < c.modes; ++i) err.push_back(c.relative_error(hz[static_cast<std::size_t>(i)], i));
    const auto [w, unmatched] = worst(c, hz);
    runs.push_back({{"order", r.order}, {"element_size_m", r.h}, {"representative_size_m", r.h_rep}, {"cells", r.cells},
                    {"coordinates", r.dofs}, {"seconds", r.seconds}, {"peak_rss_mb", r.peak_mb}, {"frequencies_hz", hz},
                    {"weighted_mac", r.match_mac}, {"relative_errors", err}, {"max_abs_relative_error", w},
                    {"modes_without_partner", unmatched}, {"max_residual", r.max_residual},
                    {"orthogonality_error", r.orthogonality}, {"rigid_body_modes", r.n_rigid},
                    {"expected_rigid_body_modes", r.expected_rigid}, {"warnings", r.warnings}});
  }
  j["runs"] = runs;
  if (c.lumped) {
    const LumpedEstimate& l = *c.lumped;
    std::vector<double> err;
    for (int i = 0; i < c.modes; ++i) err.push_back(c.relative_error(l.hz[static_cast<std::size_t>(i)], i));
    const auto [w, unmatched] = worst(c, l.hz);
    j["lumped"] = {{"coordinates", l.coordinates}, {"seconds", l.seconds}, {"frequencies_hz", l.hz},
                   {"weighted_mac", l.mac}, {"relative_errors", err}, {"max_abs_relative_error", w},
                   {"modes_without_partner", unmatched}, {"max_residual", l.max_residual},
                   {"orthogonality_error", l.orthogonality}, {"rigid_body_modes", l.n_rigid}, {"warnings", l.warnings}};
  }
  return j.dump(1) + "\n";
}

std::string convergence_markdown(const Convergence& c) {
  std::ostringstream md;
  const int k = c.modes, top = c.top_order;
  md << "# gearvib convergence: " << (c.title.empty() ? c.source : c.title) << "\n\n"
     << "Scene `" << c.source << "`" << (c.geometry.empty() ? "" : "; " + c.geometry) << ". Limit of each of the first " << k << " flexible modes (modes " << c.mode_number(0) << " to "
     << c.mode_number(k - 1) << ", numbered with the " << c.n_rigid << " rigid-body modes counted, as gearvib modes and compare number them): Richardson extrapolation "
     << "of the P" << top << " frequencies on the three finest sizes (representative size (V / cells)^(1/3))"
     << (c.extrapolated ? "" : "; fewer than three decreasing sizes, so the finest run stands for the limit") << ". Modes are "
     << (c.matched_by_shape ? "matched to the finest P" + std::to_string(top) + " run by weighted MAC >= " + g(c.pairing.mac_floor) +
                                  " (clusters closer than " + g(100.0 * c.pairing.cluster_gap) + " % as subspaces)"
                            : std::string("matched by their order (no fitted coordinates)"))
     << ". Errors are (f - limit) / limit. Each limit's uncertainty is the spread between the extrapolation at the observed "
     << "order and the one at order 2 from the two finest sizes (the step to the finest run where the order is assumed; "
     << "n/a where the finest run stands for the limit, as one run has no spread to measure); "
     << "a lumped error smaller than it is not resolved.\n\n"
     << "| mode | limit (Hz) | +/- (Hz) | order p | lumped (Hz) | weighted MAC | lumped error |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (int i = 0; i < k; ++i) {
    const double lh = c.lumped ? c.lumped->hz[static_cast<std::size_t>(i)] : NAN;
    const auto& l = c.limits[static_cast<std::size_t>(i)];
    md << "| " << c.mode_number(i) << " | " << io::format("%.2f", l.limit) << " | "
       << (std::isnan(l.uncertainty) ? std::string("n/a") : io::format("%.2g", l.uncertainty)) << " | "
       << c.limit_notes[static_cast<std::size_t>(i)] << " | " << (std::isnan(lh) ? std::string("no partner") : io::format("%.2f", lh))
       << " | " << (std::isnan(lh) ? std::string("-") : io::format("%.3f", c.lumped->mac[static_cast<std::size_t>(i)])) << " | "
       << (std::isnan(lh) ? std::string("-") : pct(c.relative_error(lh, i))) << " |\n";
  }
  for (const auto& w : c.warnings) md << "\n- warning: " << w;
  if (!c.warnings.empty()) md << "\n";
  md << "\n| model | h asked (mm) | h representative (mm) | cells | coordinates | run time (s) | peak memory (MB) | max |error|, first "
     << k << " modes | modes without partner |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ConvergenceRun& r : c.runs) {
    const auto [w, unmatched] = worst(c, run_hz(c, r));
    md << "| FE P" << r.order << " | " << io::format("%.3g", 1e3 * r.h) << " | " << io::format("%.3g", 1e3 * r.h_rep) << " | "
       << io::with_commas(r.cells) << " | " << io::with_commas(r.dofs) << " | " << sec(r.seconds) << " | "
       << io::format("%.0f", r.peak_mb) << " | " << pct(w) << " | " << unmatched << " |\n";
  }
  if (c.lumped) {
    const auto [w, unmatched] = worst(c, c.lumped->hz);
    md << "| lumped | - | - | - | " << c.lumped->coordinates << " | " << sec(c.lumped->seconds) << " | - | " << pct(w) << " | "
       << unmatched << " |\n";
  }
  md << "\nThe maximum is over the modes with a partner; a mode without one (weighted MAC below the floor: "
        "a mode the run does not resolve, or one the lumped model cannot represent) is counted in the last column.\n"
     << "\n![error against run time](convergence.svg)\n\n![error of each mode against run time](convergence_modes.svg)\n";
  double worst_residual = c.lumped ? c.lumped->max_residual : 0.0, worst_orthogonality = c.lumped ? c.lumped->orthogonality : 0.0;
  std::vector<std::string> warnings;
  if (c.lumped) warnings = c.lumped->warnings;
  for (const ConvergenceRun& r : c.runs) {
    worst_residual = std::max(worst_residual, r.max_residual);
    worst_orthogonality = std::max(worst_orthogonality, r.orthogonality);
    for (const auto& w : r.warnings) warnings.push_back(r.name + ": " + w);
  }
  md << "\n## Numerical health\n\nLargest relative residual " << g(worst_residual) << ", largest |Phi^T M Phi - I| "
     << g(worst_orthogonality) << " over all runs; rigid-body modes: lumped " << (c.lumped ? std::to_string(c.lumped->n_rigid) : "-")
     << ", FE " << c.runs.front().n_rigid << " (structure " << c.runs.front().expected_rigid << ").\n";
  if (warnings.empty())
    md << "All within tolerance (lumped " << io::format("%g", c.lumped_tolerance) << ", FE " << io::format("%g", c.fe_tolerance)
       << ", rigid counts as the structure's).\n";
  for (const auto& w : warnings) md << "\n- warning: " << w;
  if (!warnings.empty()) md << "\n";
  return md.str();
}

std::string convergence_svg(const Convergence& c) {
  std::map<int, io::Series> series;
  for (const ConvergenceRun& r : c.runs) {
    auto& sr = series[r.order];
    sr.label = "FE P" + std::to_string(r.order) + " (h = " + g(c.sizes.front()) + " ... " + g(c.sizes.back()) + " m)";
    const auto [w, unmatched] = worst(c, run_hz(c, r));
    if (unmatched == c.modes) continue;
    add_point(sr, r.seconds, w);
  }
  std::vector<io::Series> plot;
  for (auto& [order, sr] : series)
    if (sr.x.size()) plot.push_back(sr);
  if (c.lumped) {
    const auto [w, unmatched] = worst(c, c.lumped->hz);
    if (unmatched < c.modes) {
      io::Series lp;
      lp.label = "lumped (" + std::to_string(c.lumped->coordinates) + " coordinates)";
      add_point(lp, c.lumped->seconds, w);
      plot.push_back(lp);
    }
  }
  return io::line_plot_svg("Max relative frequency error of the first " + std::to_string(c.modes) + " flexible modes against run time",
                           "run time (s)", "max |relative error|", plot, log_log());
}

std::string convergence_modes_svg(const Convergence& c) {
  std::vector<io::Series> per_mode;
  const int shown = std::min(c.modes, 10);
  for (int i = 0; i < shown; ++i) {
    for (int order : c.orders) {
      io::Series sr;
      sr.colour = i;
      sr.dashed = order != c.top_order;
      if (order == c.top_order) sr.label = "mode " + std::to_string(c.mode_number(i)) + " (" + g(c.limits[static_cast<std::size_t>(i)].limit) + " Hz)";
      for (const ConvergenceRun& r : c.runs) {
        const double f = r.frequency_hz(i);
        if (r.order != order || std::isnan(f)) continue;
        add_point(sr, r.seconds, std::abs(c.relative_error(f, i)));
      }
      per_mode.push_back(sr);
    }
    const double lh = c.lumped ? c.lumped->hz[static_cast<std::size_t>(i)] : NAN;
    if (std::isnan(lh)) continue;
    io::Series lp;
    lp.colour = i;
    lp.line = false;
    lp.square = true;
    add_point(lp, c.lumped->seconds, std::abs(c.relative_error(lh, i)));
    per_mode.push_back(lp);
  }
  {  // legend entries for the line styles
    io::Series key;
    key.colour = 7;
    key.label = "FE P" + std::to_string(c.top_order);
    per_mode.push_back(key);
    if (c.orders.size() > 1) {
      key.dashed = true;
      key.label = "FE P" + std::to_string(c.orders.front()) + (c.orders.size() > 2 ? " ... lower orders" : "");
      per_mode.push_back(key);
    }
    key.line = false;
    key.square = true;
    key.label = "lumped";
    per_mode.push_back(key);
  }
  return io::line_plot_svg("Relative frequency error of each mode against run time", "run time (s)", "|relative error|", per_mode,
                           log_log());
}

std::vector<std::string> convergence_report_files() {
  return {"convergence.csv", "convergence.json", "convergence.md", "convergence.svg", "convergence_modes.svg"};
}

void write_convergence_report(const Convergence& c, const std::string& dir, const std::vector<std::string>& inputs) {
  const auto out = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  io::write_output(out("convergence.csv"), convergence_csv(c), inputs);
  io::write_output(out("convergence.json"), convergence_json(c), inputs);
  io::write_output(out("convergence.md"), convergence_markdown(c), inputs);
  io::write_output(out("convergence.svg"), convergence_svg(c), inputs);
  io::write_output(out("convergence_modes.svg"), convergence_modes_svg(c), inputs);
}

}  // namespace gearvib::studies
