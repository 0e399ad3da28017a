#include "gearvib/studies/compare_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gearvib/core/document.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/write_fem.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/shape_svg.hpp"
#include "gearvib/studies/health.hpp"

namespace gearvib::studies {

namespace {

using io::Table;

std::string f(const char* format, double v) { return io::format(format, v); }

/// Why the not-checked modes were not, and what would check them.
std::string not_checked_reason(const Comparison& run) {
  const auto& c = run.correlation;
  std::string why = "the FE modes stop at " + f("%.0f Hz", c.reach_hz * (1.0 + run.options.tolerance)) +
                    ", so no FE mode can pair with a lumped mode above " + f("%.0f Hz", c.reach_hz);
  if (run.fe_modes_needed > 0)
    why += "; about " + std::to_string(run.fe_modes_needed) + " flexible FE modes would reach the band (--modes " +
           std::to_string(run.fe_modes_needed) + "; " +
           (run.fe_capped ? std::string("the cap given was ") : std::string("the automatic request stopped at ")) +
           std::to_string(run.fe_requests.empty() ? 0 : run.fe_requests.back()) + ")";
  return why;
}

/// The lumped mode numbers (1-based, rigid modes counted) of flexible-mode indices.
std::string mode_list(const Comparison& run, const std::vector<int>& modes) {
  std::string s;
  for (int i : modes)
    s += (s.empty() ? "" : ", ") + std::to_string(i + run.lumped.n_rigid + 1) + " (" +
         f("%.0f Hz", run.lumped.frequencies_hz(i + run.lumped.n_rigid)) + ")";
  return s;
}

/// One picture of the report's shapes/ folder: a failed pair (its lumped mode and FE partner,
/// or the FE mode nearest by weighted MAC when it has none) or an unpaired FE mode (with the
/// lumped mode nearest by weighted MAC). Mode indices count the rigid-body modes; −1 none.
struct ShapePicture {
  std::string file;       ///< relative to the report folder
  int lumped = -1, fe = -1;
  bool partners = false;     ///< the two are a correlation pair
  bool unpaired_fe = false;  ///< the picture is of an unpaired FE mode (the lumped one is its nearest)
  std::string caption;       ///< what it shows, one line
  std::string reason;        ///< why the mode failed or has no partner

};

std::vector<ShapePicture> shape_pictures(const Comparison& run) {
  std::vector<ShapePicture> out;
  if (!run.complete()) return out;
  const auto& c = run.correlation;
  const int lr = run.lumped.n_rigid, fr = run.fe.n_rigid;
  for (const auto& p : c.pairs) {
    if (p.pass) continue;
    ShapePicture s;
    s.lumped = p.lumped + lr;
    s.file = "shapes/lumped_mode_" + f("%02.0f", s.lumped + 1.0) + ".svg";
    s.fe = p.nearest_fe >= 0 ? p.nearest_fe + fr : -1;
    s.partners = p.fe >= 0;
    s.caption = "lumped mode " + std::to_string(s.lumped + 1) + " (" + f("%.1f Hz", run.lumped.frequencies_hz(s.lumped)) + ")" +
                (s.partners ? " against its FE partner, mode " + std::to_string(s.fe + 1) + " (" + f("%.1f Hz", p.fe_hz) + "): " +
                                  f("%+.2f %%", 100.0 * p.delta) + ", weighted MAC " + f("%.3f", p.weighted_mac)
                            : std::string(": no FE partner") +
                                  (s.fe >= 0 ? "; nearest FE mode " + std::to_string(s.fe + 1) + " (" +
                                                   f("%.1f Hz", run.fe.frequencies_hz(s.fe)) + ")"
                                             : ""));
    s.reason = p.reason;
    out.push_back(s);
  }
  for (std::size_t k = 0; k < c.unpaired_fe.size(); ++k) {
    ShapePicture s;
    const int j = c.unpaired_fe[k];
    s.fe = j + fr;
    s.unpaired_fe = true;
    s.file = "shapes/fe_mode_" + f("%02.0f", s.fe + 1.0) + ".svg";
    const int i = c.unpaired_nearest_lumped[k];
    s.lumped = i >= 0 ? i + lr : -1;
    s.reason = run.unpaired_why[k];
    s.caption = "FE mode " + std::to_string(s.fe + 1) + " (" + f("%.1f Hz", run.fe.frequencies_hz(s.fe)) +
                "): no lumped partner" +
                (s.lumped >= 0 ? "; nearest lumped mode " + std::to_string(s.lumped + 1) + " (" +
                                     f("%.1f Hz", run.lumped.frequencies_hz(s.lumped)) + ")"
                               : "");
    out.push_back(s);
  }
  return out;
}

/// Draws every picture of shape_pictures(): the FE bodies (sampled at their nodes) above the
/// lumped rigid bodies, the FE shape's sign chosen to match the lumped one.
void write_shape_pictures(const Comparison& run, const std::vector<ShapePicture>& pictures, const std::string& dir,
                          const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (pictures.empty()) return;
  std::vector<std::string> names;
  for (const auto& p : pictures) names.push_back(fs::path(p.file).filename().string());
  io::prepare_output_folder((fs::path(dir) / "shapes").string(), names, inputs, "report");
  const lumped::GearTrain train = lumped::make_gear_train(run.scene);
  const Eigen::MatrixXd full = lumped::expand(run.system, run.lumped.shapes);
  const int lr = run.lumped.n_rigid, fr = run.fe.n_rigid;
  const io::FemOutline outline = io::fem_outline(run.fe, train);
  // legends: body names, with the FE body's rigidity (its fitted rigid motion's share of its kinetic energy)
  const std::vector<std::string> part_name = io::outline_part_names(train);
  std::vector<int> rigidity_row(train.bodies.size(), -1);
  for (std::size_t r = 0; r < run.fe.reference_group.size(); ++r)
    for (std::size_t b = 0; b < train.bodies.size(); ++b)
      if (run.fe.group_names[static_cast<std::size_t>(run.fe.reference_group[r])] == fem::body_group_name(static_cast<int>(b)))
        rigidity_row[b] = static_cast<int>(r);
  for (const auto& p : pictures) {
    std::vector<io::ShapeRow> rows;
    // the FE shape turned toward the lumped one: the sign of their cross-orthogonality
    const double sign = p.lumped >= 0 && p.fe >= 0 && run.correlation.cross_orthogonality(p.lumped - lr, p.fe - fr) < 0.0 ? -1.0 : 1.0;
    if (p.fe >= 0) {
      io::ShapeRow row;
      row.label = "FE mode " + std::to_string(p.fe + 1) + ", " + f("%.2f Hz", run.fe.frequencies_hz(p.fe)) +
                  (p.partners || p.unpaired_fe ? "" : " (nearest by weighted MAC, not a partner)");
      row.wires = io::fem_mode_wires(run.fe, outline, p.fe, sign);
      for (std::size_t b = 0; b < part_name.size(); ++b) {
        const int r = b < rigidity_row.size() ? rigidity_row[b] : -1;
        row.legend.emplace_back(static_cast<int>(b), part_name[b] + (r >= 0 ? f(" rigidity %.3f", run.fe.body_rigidity(r, p.fe)) : ""));
      }
      rows.push_back(std::move(row));
    }
    if (p.lumped >= 0) {
      io::ShapeRow row;
      row.label = "lumped mode " + std::to_string(p.lumped + 1) + ", " + f("%.2f Hz", run.lumped.frequencies_hz(p.lumped)) +
                  (p.unpaired_fe ? " (nearest by weighted MAC, not a partner)" : "");
      row.wires = io::lumped_wires(train, run.system, full.col(p.lumped));
      for (std::size_t b = 0; b < part_name.size(); ++b) row.legend.emplace_back(static_cast<int>(b), part_name[b]);
      rows.push_back(std::move(row));
    }
    io::write_output((fs::path(dir) / p.file).string(),
                     io::shape_svg(p.caption,
                                   {p.reason, "grey: at rest; colour: displaced by the mode, each row scaled to its own largest motion (8 % of the layout's size)",
                                    "FE: the solid's nodes nearest each body's outline; rigidity: the share of the body's kinetic energy its rigid motion carries"},
                                   rows),
                     inputs);
  }
}

Table stiffness_table(const Comparison& run) {
  Table t;
  t.header = {"component", "direction", "lumped", "FE (condensed)", "FE / lumped"};
  for (const auto& k : run.stiffness) {
    const std::string unit = is_translational(k.direction) ? " N/m" : " N m/rad";
    t.rows.push_back({k.component.name, to_string(k.direction), k.lumped ? f("%.4g", *k.lumped) + unit : "rigid", f("%.4g", k.fe) + unit,
                      k.lumped ? f("%.3f", k.ratio) : "rigid / " + f("%.4g", k.fe) + unit});
    // a difference the verdict weighs, not a failure of its own: amber
    t.note.push_back(!k.lumped || std::abs(k.ratio - 1.0) > run.options.tolerance);
  }
  return t;
}

Table assumptions_table(const Comparison& run) {
  Table t;
  t.header = {"component", "lumped model", "FE model", "the models differ"};
  for (const auto& a : run.assumptions) {
    t.rows.push_back({a.component.name, a.lumped, a.fe, a.differs ? "yes" : "no"});
    t.note.push_back(a.differs);
  }
  return t;
}

/// The FE modes computed above the band that the comparison does not use, and their residual
/// ("" when there are none): the health check leaves them out, and says so.
std::string unused_modes_note(const Comparison& run) {
  const int used = run.fe_modes_used, n = run.fe.n_modes();
  if (used >= n || run.fe.residuals.size() < n) return "";
  return std::to_string(n - used) + " FE modes computed above the band (" + f("%.0f", run.fe.frequencies_hz(used)) + "-" +
         f("%.0f Hz", run.fe.frequencies_hz(n - 1)) + ", largest residual " + f("%.1e", run.fe.residuals.tail(n - used).maxCoeff()) +
         ") are not used by the comparison and not judged by its health check.";
}

/// One paragraph: what failed, and the suspects ranked by how many modes each explains.
std::string causes_summary(const Comparison& run) {
  const auto& c = run.correlation;
  int failed = 0;
  for (const auto& p : c.pairs) failed += p.pass ? 0 : 1;
  const int not_checked = static_cast<int>(c.not_checked.size());
  if (failed == 0 && not_checked == 0) return "Every lumped mode in the band pairs with an FE mode within the criteria.";
  const auto modes = [](int n) { return std::to_string(n) + " lumped mode" + (n == 1 ? "" : "s"); };
  std::string s = failed && not_checked ? modes(failed) + " failed and " + std::to_string(not_checked) + " were not checked"
                  : failed              ? modes(failed) + " failed"
                                        : modes(not_checked) + (not_checked == 1 ? " was" : " were") + " not checked";
  s += ". ";
  // Failed modes that neither a measured attribution nor a differing assumption explains: no FE
  // partner to measure the substitutions against.
  int unexplained = 0;
  for (std::size_t k = 0; k < c.pairs.size() && k < run.causes.size(); ++k) {
    if (c.pairs[k].pass) continue;
    bool suspect = k < run.attribution.pairs.size() && !run.attribution.pairs[k].stiffness.empty();
    for (const auto& cause : run.causes[k]) suspect = suspect || cause.suspected.has_value();
    unexplained += suspect ? 0 : 1;
  }
  const std::string rest = unexplained == 0 ? ""
      : " " + modes(unexplained) + " without an FE partner " + (unexplained == 1 ? "has" : "have") +
            " no measured attribution (the nearest FE mode of each is in its reason).";
  if (run.cause_ranking.empty()) return s + "No substitution or differing assumption explains them." + rest;
  s += "What moves them, ranked by how many of these modes each explains (the FE component whose substitution into the "
       "lumped model moves the mode most, else the differing assumption its strain energy loads most): ";
  for (std::size_t k = 0; k < run.cause_ranking.size(); ++k)
    s += (k ? "; " : "") + run.cause_ranking[k].first + " (" + std::to_string(run.cause_ranking[k].second) + " mode" +
         (run.cause_ranking[k].second == 1 ? "" : "s") + ")";
  return s + "." + rest;
}

/// A list of lumped mode numbers: "20-21", "4, 5, 7".
std::string numbers(std::vector<int> modes) {
  std::sort(modes.begin(), modes.end());
  std::string s;
  for (std::size_t a = 0; a < modes.size();) {
    std::size_t b = a;
    while (b + 1 < modes.size() && modes[b + 1] == modes[b] + 1) ++b;
    s += (s.empty() ? "" : ", ") + std::to_string(modes[a]) + (b > a ? "-" + std::to_string(modes[b]) : "");
    a = b + 1;
  }
  return s;
}

/// The next steps as sentences, most Δf removed first.
std::vector<std::string> next_step_lines(const Comparison& run) {
  std::vector<std::string> lines;
  for (const NextStep& step : run.next_steps) {
    const std::string modes = (step.modes.size() == 1 ? "mode " : "modes ") + numbers(step.modes);
    const std::string ratio = step.ratio_min == step.ratio_max ? f("%.2f", step.ratio_min) : f("%.2f", step.ratio_min) + "-" + f("%.2f", step.ratio_max);
    const std::string removes = ": put into the lumped model, the FE's moves them by up to " + f("%.1f %%", 100.0 * step.delta);
    const std::string fix = ". Use the FE-calibrated stiffness (calibrated_stiffness.toml, [calibration] stiffness_file)";
    switch (step.action) {
      case NextStep::Action::use_fe_stiffness:
        if (step.component.kind == Component::Kind::countershaft)
          lines.push_back(step.component.name + " is " + ratio + "x as stiff in the FE along " + modes + " (the FE shaft's free span between its hub faces is " +
                          f("%.3f m", step.free_span) + ", the lumped shaft's length " + f("%.3f m", step.lumped_length) +
                          " from mid-plane to mid-plane, and the hubs stiffen it across the face widths)" + removes + fix +
                          ", or give the lumped shaft that stiffness.");
        else if (step.component.kind == Component::Kind::hub_path)
          lines.push_back(step.component.name.substr(0, step.component.name.rfind(" hub path")) + "'s bearings" +
                          (step.shaft_end ? " and shaft end act" : " act") + " through a disc that leaves them " + ratio +
                          "x their stiffness along " + modes + removes + fix + ", or check where the bearings really sit.");
        else
          lines.push_back(step.component.name + ": the discs between each body's mass and its teeth leave " + ratio + "x of k_m along " + modes +
                          removes + fix + ", or give the mesh its k_eff.");
        break;
      case NextStep::Action::refine_shaft:
        lines.push_back("Model " + step.component.name + " with " + std::to_string(step.elements) + " Timoshenko elements (its mass at more stations): " +
                        (step.finds_partners ? modes + " then find their FE partners (moved by up to " + f("%.1f %%", 100.0 * step.delta) + "); "
                         : step.modes.empty() ? std::string()
                                              : "it moves " + modes + " by up to " + f("%.1f %%", 100.0 * step.delta) + "; ") +
                        std::to_string(step.passed) + " of " + std::to_string(step.judged) + " modes then pass, against " +
                        std::to_string(step.passed_before) + " now.");
        break;
      case NextStep::Action::disc_modes:
        lines.push_back((step.modes.size() == 1 ? "Mode " : "Modes ") + numbers(step.modes) + ": " +
                        (step.component.index >= 0 ? step.component.name + " deforms in the FE partner; " : std::string()) +
                        "what no stiffness change reaches (disc inertia and disc modes, up to " + f("%.1f %%", 100.0 * step.delta) +
                        "): judge these with the FE model.");
        break;
    }
  }
  return lines;
}

/// Per failed pair with an attribution: each substitution's share of its Δf and its ratio along
/// the mode, then the interaction, the remainder and the shaft refinements (`numeric`: the CSV of
/// every pair).
Table attribution_table(const Comparison& run, bool numeric) {
  Table t;
  t.header = numeric ? std::vector<std::string>{"lumped_mode", "pass", "delta_f_percent", "component", "fe_over_lumped_along_mode", "delta_f_carried_percent"}
                     : std::vector<std::string>{"mode", "delta f", "component", "FE / lumped along the mode", "of delta f"};
  const auto pct = [&](double v) { return v == v ? (numeric ? f("%.6g", 100.0 * v) : f("%+.2f %%", 100.0 * v)) : std::string(numeric ? "" : "-"); };
  for (std::size_t k = 0; k < run.correlation.pairs.size() && k < run.attribution.pairs.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    const ModeAttribution& a = run.attribution.pairs[k];
    if ((!numeric && p.pass) || p.fe < 0) continue;
    const std::string mode = std::to_string(p.lumped + run.lumped.n_rigid + 1);
    const auto row = [&](const std::string& component, const std::string& ratio, double delta) {
      std::vector<std::string> r{mode};
      if (numeric) r.push_back(p.pass ? "1" : "0");
      for (const auto& cell : {pct(p.delta), component, ratio, pct(delta)}) r.push_back(cell);
      t.rows.push_back(r);
      t.highlight.push_back(!numeric && delta == delta && std::abs(delta) > run.options.tolerance);
    };
    for (const auto& d : a.stiffness)
      row(d.component.name, d.ratio ? f(numeric ? "%.6g" : "%.3f", *d.ratio) : (numeric ? "" : "rigid / FE"), d.delta);
    row("interaction", "", a.interaction);
    row("remainder (disc inertia and disc modes)", "", k < run.split.size() ? run.split[k].remainder : NAN);
    for (const auto& m : a.mass_distribution) row(m.component.name + " refined to " + std::to_string(m.elements) + " elements", "", m.delta);
  }
  return t;
}

Table settings_table(const Comparison& run) {
  const fem::Solution& fe = run.fe;
  std::string shafts;
  for (const auto& s : run.scene.countershafts)
    shafts += (shafts.empty() ? "" : ", ") + std::string(lumped::to_string(s.model)) +
              (s.model == lumped::ShaftModel::timoshenko ? " (" + std::to_string(s.elements) + " el.)" : "");
  Table t;
  t.header = {"", "lumped model", "FE model"};
  t.rows = {
      {"coordinates solved", std::to_string(run.system.n_dofs()), std::to_string(fe.n_dofs) + " (" + std::to_string(fe.n_fe_dofs) + " FE, " + std::to_string(fe.n_constrained) + " tied to reference nodes)"},
      {"discretisation", "rigid gear bodies; counter-shafts: " + (shafts.empty() ? std::string("none") : shafts),
       "P" + std::to_string(fe.order) + (fe.curved ? " curved" : "") + " tetrahedra, " + std::to_string(fe.n_cells) + " cells, mesh " + run.mesh_name + ", coupling " + lumped::to_string(run.scene.fem.coupling_surface) +
           " (rigid), shaft ends " + lumped::to_string(run.scene.fem.shaft_ends)},
      {"solver", "dense symmetric (" + run.lumped.precision + ")", fe.solver + ", shift " + f("%.4g rad^2/s^2", fe.shift)},
      {"rigid-body modes", std::to_string(run.lumped.n_rigid), std::to_string(fe.n_rigid) + " (structure: " + std::to_string(fe.expected_rigid) + ")"},
      {"max relative residual", f("%.2e", run.lumped.max_residual), f("%.2e", fe.max_residual)},
      {"|Phi^T M Phi - I|", f("%.2e", run.lumped.orthogonality_error), f("%.2e", fe.orthogonality)},
      {"conditioning", f("%.3g", run.lumped.condition) + " (>= " + f("%.1f", run.lumped.min_digits) + " digits)", "-"},
      {"modes", std::to_string(run.lumped.n_modes()), std::to_string(fe.n_modes())},
      {"run time", f("%.4f s", run.lumped_seconds), f("%.2f s", run.fe_seconds)}};
  std::string stages;
  for (const auto& c : fe.costs) stages += (stages.empty() ? "" : ", ") + c.stage + " " + f("%.2f s", c.seconds);
  t.rows.push_back({"FE stages", "-", stages + f(" (peak %.0f MB)", fe.costs.empty() ? 0.0 : fe.costs.back().peak_rss_mb)});
  return t;
}

/// Every lumped flexible mode in the band: the pairs, then the modes the FE did not reach. For
/// reading (`numeric` false: units and signs) or for a spreadsheet (true: bare numbers, empty
/// where there is none, Δf in percent).
Table pairs_table(const Comparison& run, bool numeric) {
  Table t;
  t.header = numeric ? std::vector<std::string>{"lumped_mode", "f_lumped_hz", "fe_mode", "f_fe_hz", "delta_f_percent",
                                                "delta_f_stiffness_percent", "delta_f_remainder_percent", "mac",
                                                "weighted_mac", "xor", "cluster", "subspace_mac", "verdict", "why"}
                     : std::vector<std::string>{"lumped mode", "f lumped (Hz)", "FE mode", "f FE (Hz)", "delta f",
                                                "of it: stiffness", "of it: remainder", "MAC",
                                                "weighted MAC", "XOR", "cluster", "subspace MAC", "verdict", "why"};
  const std::string none = numeric ? "" : "-";
  const auto& c = run.correlation;
  const auto percent = [&](double v) { return v != v ? none : numeric ? f("%.4f", 100.0 * v) : f("%+.2f %%", 100.0 * v); };
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    const auto& p = c.pairs[k];
    const int lumped_mode = p.lumped + run.lumped.n_rigid + 1, fe_mode = p.fe >= 0 ? p.fe + run.fe.n_rigid + 1 : 0;
    const bool has = p.fe >= 0;
    const DeltaSplit split = k < run.split.size() ? run.split[k] : DeltaSplit{};
    t.rows.push_back({std::to_string(lumped_mode), f("%.2f", p.lumped_hz), has ? std::to_string(fe_mode) : none,
                      has ? f("%.2f", p.fe_hz) : none, has ? percent(p.delta) : none, percent(split.stiffness),
                      percent(split.remainder),
                      has ? f("%.3f", p.mac) : none, has ? f("%.3f", p.weighted_mac) : none,
                      has ? f("%+.3f", p.cross_orthogonality) : none,
                      p.cluster >= 0 ? std::to_string(p.cluster + 1) : "", p.cluster >= 0 ? f("%.3f", p.subspace_mac) : "",
                      p.pass ? "pass" : "FAIL", p.reason});
    t.highlight.push_back(!p.pass);
  }
  for (int i : c.not_checked) {
    t.rows.push_back({std::to_string(i + run.lumped.n_rigid + 1), f("%.2f", run.lumped.frequencies_hz(i + run.lumped.n_rigid)),
                      none, none, none, none, none, none, none, none, "", "", "not checked", not_checked_reason(run)});
    t.highlight.push_back(true);
  }
  return t;
}

Table unpaired_table(const Comparison& run) {
  Table t;
  t.header = {"FE mode", "f FE (Hz)", "what it is"};
  for (std::size_t k = 0; k < run.correlation.unpaired_fe.size(); ++k) {
    const int j = run.correlation.unpaired_fe[k];
    t.rows.push_back({std::to_string(j + run.fe.n_rigid + 1), f("%.2f", run.fe.frequencies_hz(run.fe.n_rigid + j)),
                      run.unpaired_why[k]});
  }
  return t;
}

Table comac_table(const Comparison& run) {
  Table t;
  t.header = {"coordinate", "COMAC"};
  for (std::size_t r = 0; r < run.fe.coordinates.size(); ++r)
    t.rows.push_back({run.fe.coordinates[r].label, f("%.3f", run.correlation.comac(static_cast<Eigen::Index>(r)))});
  return t;
}

std::string matrix_csv(const Eigen::MatrixXd& m, int row_offset, int col_offset) {
  std::ostringstream s;
  s << "lumped_mode\\fe_mode";
  for (int j = 0; j < m.cols(); ++j) s << "," << j + col_offset;
  s << "\n";
  for (int i = 0; i < m.rows(); ++i) {
    s << i + row_offset;
    for (int j = 0; j < m.cols(); ++j) s << "," << f("%.6g", m(i, j));
    s << "\n";
  }
  return s.str();
}

/// The calibrated model's pairs: its mode against the FE partner, the Δf split, whether judged.
Table calibrated_table(const Comparison& run, bool numeric) {
  const CalibratedModel& cal = run.calibrated;
  Table t;
  t.header = numeric ? std::vector<std::string>{"calibrated_mode", "f_calibrated_hz", "paper_mode", "fe_mode", "f_fe_hz",
                                                "delta_f_percent", "paper_delta_f_percent", "paper_delta_f_stiffness_percent", "weighted_mac",
                                                "fe_least_body_rigidity", "judged", "verdict"}
                     : std::vector<std::string>{"calibrated mode", "f calibrated (Hz)", "paper mode", "FE mode", "f FE (Hz)",
                                                "delta f", "paper's delta f", "of it: stiffness", "weighted MAC", "FE discs rigid",
                                                "judged", "verdict"};
  const std::string none = numeric ? "" : "-";
  const auto percent = [&](double v) { return v != v ? none : numeric ? f("%.4f", 100.0 * v) : f("%+.2f %%", 100.0 * v); };
  for (std::size_t k = 0; k < cal.correlation.pairs.size(); ++k) {
    const auto& p = cal.correlation.pairs[k];
    const DeltaSplit& d = cal.split[k];
    const bool has = p.fe >= 0;
    const bool judged = cal.judged[k];
    t.rows.push_back({std::to_string(p.lumped + cal.modes.n_rigid + 1), f("%.2f", p.lumped_hz),
                      d.paper_mode >= 0 ? std::to_string(d.paper_mode + run.lumped.n_rigid + 1) : none,
                      has ? std::to_string(p.fe + run.fe.n_rigid + 1) : none, has ? f("%.2f", p.fe_hz) : none,
                      has ? percent(p.delta) : none, percent(d.stiffness + d.remainder), percent(d.stiffness),
                      has ? f("%.3f", p.weighted_mac) : none,
                      cal.partner_rigidity[k] == cal.partner_rigidity[k] ? (numeric ? f("%.4f", cal.partner_rigidity[k]) : io::percent(cal.partner_rigidity[k])) : none,
                      judged ? "yes" : "no (its discs deform)", !judged ? "-" : p.pass ? "pass" : "FAIL"});
    t.highlight.push_back(judged && !p.pass);
  }
  return t;
}

/// What the calibrated model is, in one paragraph.
std::string calibration_note(const Comparison& run) {
  return "The paper's lumped model with the FE solids' stiffness statically condensed onto the lumped coordinates in place of "
         "its counter-shafts and rigid discs (each mesh k_m in series with its discs' compliance between hub and teeth), and the "
         "lumped model's own coordinates and masses (a Timoshenko counter-shaft keeps its inner stations, whose elements stay; "
         "condensed onto the bodies the stiffness is the FE's): at lumped cost, it differs from the FE only in what static "
         "condensation cannot hold, the discs' inertia and modes. Its verdict covers "
         "the modes whose FE partner keeps every gear body at least " + io::percent(run.calibrated.rigidity_floor) + " rigid. Use its stiffness in any "
         "scene with [calibration] stiffness_file = \"calibrated_stiffness.toml\". Condensed stiffness off exact rigid-body "
         "invariance by " + f("%.1e", run.calibrated.solids.rigid_residual) + " (relative) before projection.";
}

/// One sentence per failed paper mode with a known split.
std::vector<std::string> split_lines(const Comparison& run) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < run.correlation.pairs.size() && k < run.split.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    const DeltaSplit& d = run.split[k];
    if (p.pass || !d.known()) continue;
    out.push_back("mode " + std::to_string(p.lumped + run.lumped.n_rigid + 1) + ": delta f " + f("%+.2f %%", 100.0 * p.delta) +
                  " = stiffness " + f("%+.2f %%", 100.0 * d.stiffness) + " (paper model to calibrated) + remainder " +
                  f("%+.2f %%", 100.0 * d.remainder) + " (calibrated to FE: disc inertia and disc modes)");
  }
  return out;
}

}  // namespace

std::vector<std::string> health_warnings(const Comparison& run) {
  std::vector<std::string> w = lumped_health_warnings(run.lumped, run.lumped_options);
  for (auto& line : fe_health_warnings(run.fe, run.fe_modes_used)) w.push_back(std::move(line));
  if (!run.correlation.rigid_counts_agree)
    w.push_back("rigid-body modes: lumped " + std::to_string(run.lumped.n_rigid) + ", FE " + std::to_string(run.fe.n_rigid));
  return w;
}

std::string correlation_table(const Comparison& run) {
  std::ostringstream s;
  s << run.scene_path << ": lumped (" << run.system.n_dofs() << " coordinates, " << f("%.3f s", run.lumped_seconds)
    << ") against FE (P" << run.fe.order << ", " << run.fe.n_dofs << " coordinates, " << f("%.1f s", run.fe_seconds) << ")\n";
  s << " mode  lumped Hz      FE Hz  delta f     wMAC  verdict\n";
  for (const auto& p : run.correlation.pairs) {
    char line[256];
    if (p.fe >= 0)
      std::snprintf(line, sizeof line, "%5d %10.2f %10.2f %+7.2f %% %7.3f  %s", p.lumped + run.lumped.n_rigid + 1,
                    p.lumped_hz, p.fe_hz, 100.0 * p.delta, p.weighted_mac, p.pass ? "pass" : "FAIL");
    else
      std::snprintf(line, sizeof line, "%5d %10.2f %10s %9s %7s  FAIL", p.lumped + run.lumped.n_rigid + 1, p.lumped_hz, "-", "-", "-");
    s << line;
    if (!p.pass) s << "  (" << p.reason << ")";
    s << "\n";
  }
  for (int i : run.correlation.not_checked) {
    char line[128];
    std::snprintf(line, sizeof line, "%5d %10.2f %10s %9s %7s  NOT CHECKED", i + run.lumped.n_rigid + 1,
                  run.lumped.frequencies_hz(i + run.lumped.n_rigid), "-", "-", "-");
    s << line << "\n";
  }
  if (!run.correlation.not_checked.empty())
    s << "not checked: lumped modes " << mode_list(run, run.correlation.not_checked) << ": " << not_checked_reason(run) << "\n";
  if (!run.correlation.outside_band.empty())
    s << "outside the band ("
      << (run.correlation.band_min_hz > 0.0 ? f("%.0f", run.correlation.band_min_hz) + " to " + f("%.0f Hz", run.correlation.band_max_hz)
                                            : "above " + f("%.0f Hz", run.correlation.band_max_hz))
      << "), not judged: lumped modes " << mode_list(run, run.correlation.outside_band) << "\n";
  for (std::size_t k = 0; k < run.correlation.unpaired_fe.size(); ++k) {
    const int j = run.correlation.unpaired_fe[k];
    s << "FE mode " << j + run.fe.n_rigid + 1 << " at " << f("%.2f Hz", run.fe.frequencies_hz(run.fe.n_rigid + j))
      << " has no lumped partner: " << run.unpaired_why[k] << "\n";
  }
  for (const auto& a : run.assumptions)
    if (a.differs) s << "the models differ: " << a.component.name << ": lumped " << a.lumped << "; FE " << a.fe << "\n";
  s << "causes: " << causes_summary(run) << "\n";
  for (const auto& line : next_step_lines(run)) s << "next: " << line << "\n";
  for (const auto& line : split_lines(run)) s << "split: " << line << "\n";
  if (!run.calibrated.summary.empty()) s << "calibrated lumped model: " << run.calibrated.summary << "\n";
  for (const auto& w : health_warnings(run)) s << "warning: " << w << "\n";
  return s.str();
}

namespace {
nlohmann::ordered_json number_or_null(double v) { return v == v ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

/// The FE modes the comparison used and the first one above (which shows the band is reached):
/// frequencies, least body rigidity and fitted shapes on the lumped coordinates, for `gearvib
/// update --from` (docs/update.md).
nlohmann::ordered_json fe_modes_json(const Comparison& run) {
  const auto& fe = run.fe;
  std::vector<std::string> labels;
  for (const auto& c : fe.coordinates) labels.push_back(c.label);
  auto modes = nlohmann::ordered_json::array();
  const int count = std::min(fe.n_modes(), run.fe_modes_used + 1);
  for (int m = 0; m < count && m < fe.fitted.cols(); ++m) {
    const Eigen::VectorXd shape = fe.fitted.col(m);
    modes.push_back({{"mode", m + 1}, {"frequency_hz", fe.frequencies_hz(m)},
                     {"rigidity", fe.body_rigidity.rows() ? fe.body_rigidity.col(m).minCoeff() : 1.0},
                     {"shape", std::vector<double>(shape.data(), shape.data() + shape.size())}});
  }
  return {{"coordinates", labels}, {"n_rigid", fe.n_rigid}, {"seconds", run.fe_seconds}, {"modes", modes}};
}
}  // namespace

std::string correlation_json(const Comparison& run) {
  const auto& c = run.correlation;
  nlohmann::ordered_json j;
  j["scene"] = run.scene_path;
  j["pass"] = c.pass;
  j["summary"] = c.summary;
  j["mac_floor"] = run.options.mac_floor;
  j["tolerance"] = run.options.tolerance;
  j["band_max_hz"] = c.band_max_hz;
  j["band_min_hz"] = c.band_min_hz;
  j["reach_hz"] = c.reach_hz;
  auto assumptions = nlohmann::ordered_json::array();
  for (const auto& a : run.assumptions)
    assumptions.push_back({{"component", a.component.name}, {"lumped", a.lumped}, {"fe", a.fe}, {"differs", a.differs},
                           {"difference", a.difference}});
  j["assumptions"] = assumptions;
  const auto numbers = [&](const std::vector<int>& modes) {
    std::vector<int> out;
    for (int i : modes) out.push_back(i + run.lumped.n_rigid + 1);
    return out;
  };
  j["not_checked"] = numbers(c.not_checked);
  j["outside_band"] = numbers(c.outside_band);
  j["fe_requests"] = run.fe_requests;
  j["fe_modes_capped"] = run.fe_capped;
  j["fe_modes_needed"] = run.fe_modes_needed;
  auto ranking = nlohmann::ordered_json::array();
  for (const auto& [suspect, modes] : run.cause_ranking) ranking.push_back({{"suspect", suspect}, {"modes", modes}});
  j["cause_ranking"] = ranking;
  auto steps = nlohmann::ordered_json::array();
  const auto lines = next_step_lines(run);
  for (std::size_t k = 0; k < run.next_steps.size(); ++k) {
    const NextStep& step = run.next_steps[k];
    const char* action = step.action == NextStep::Action::use_fe_stiffness ? "use_fe_stiffness"
                         : step.action == NextStep::Action::refine_shaft   ? "refine_shaft"
                                                                            : "disc_modes";
    steps.push_back({{"action", action}, {"component", step.component.name}, {"modes", step.modes}, {"delta", step.delta},
                     {"text", k < lines.size() ? lines[k] : ""}});
    if (step.action == NextStep::Action::use_fe_stiffness) steps.back()["ratio"] = {step.ratio_min, step.ratio_max};
    if (step.action == NextStep::Action::refine_shaft)
      steps.back()["elements"] = step.elements, steps.back()["passed"] = step.passed, steps.back()["passed_before"] = step.passed_before;
  }
  j["next_steps"] = steps;
  j["attribution"] = {{"substitutions", run.attribution.substitutions.size()}, {"solves", run.attribution.solves},
                      {"seconds", run.attribution.seconds}};
  auto stiffness = nlohmann::ordered_json::array();
  for (const auto& k : run.stiffness)
    stiffness.push_back({{"component", k.component.name}, {"direction", to_string(k.direction)},
                         {"lumped", k.lumped ? nlohmann::ordered_json(*k.lumped) : nlohmann::ordered_json(nullptr)},
                         {"fe", k.fe}, {"ratio", k.lumped ? nlohmann::ordered_json(k.ratio) : nlohmann::ordered_json(nullptr)}});
  j["stiffness"] = stiffness;
  j["lumped"] = {{"coordinates", run.system.n_dofs()}, {"rigid_body_modes", run.lumped.n_rigid},
                 {"max_residual", run.lumped.max_residual}, {"orthogonality_error", run.lumped.orthogonality_error},
                 {"min_digits", run.lumped.min_digits}, {"seconds", run.lumped_seconds}};
  auto stages = nlohmann::ordered_json::array();
  for (const auto& s : run.fe.costs) stages.push_back({{"stage", s.stage}, {"seconds", s.seconds}, {"peak_rss_mb", s.peak_rss_mb}});
  j["fe"] = {{"element_order", run.fe.order}, {"cells", run.fe.n_cells}, {"dofs", run.fe.n_dofs}, {"fe_dofs", run.fe.n_fe_dofs},
             {"mesh", run.mesh_name}, {"geometry", run.fe.curved ? "curved" : "straight"}, {"coupling_surface", lumped::to_string(run.scene.fem.coupling_surface)},
             {"shaft_ends", lumped::to_string(run.scene.fem.shaft_ends)},
             {"solver", run.fe.solver}, {"ranks", run.fe.ranks}, {"shift_rad2_per_s2", run.fe.shift}, {"rigid_body_modes", run.fe.n_rigid},
             {"max_residual", run.fe.max_residual}, {"modes_used", run.fe_modes_used},
             {"max_residual_of_modes_used", run.fe_modes_used > 0 && run.fe_modes_used <= run.fe.residuals.size()
                                                ? run.fe.residuals.head(run.fe_modes_used).maxCoeff() : run.fe.max_residual},
             {"orthogonality_error", run.fe.orthogonality},
             {"status", gearvib::to_string(run.fe.status)}, {"seconds", run.fe_seconds}, {"stages", stages}};
  j["fe_fingerprint"] = run.fe_fingerprint;
  j["fe_modes"] = fe_modes_json(run);
  auto pairs = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    const auto& p = c.pairs[k];
    auto causes = nlohmann::ordered_json::array();
    if (k < run.causes.size())
      for (const auto& cause : run.causes[k])
        causes.push_back({{"component", cause.component.name}, {"direction", to_string(cause.direction)},
                          {"ratio", cause.ratio ? nlohmann::ordered_json(*cause.ratio) : nlohmann::ordered_json(nullptr)},
                          {"strain_energy_share", cause.strain_energy_share}, {"suspect", cause.suspect},
                          {"detail", cause.detail}});
    pairs.push_back({{"lumped_mode", p.lumped + run.lumped.n_rigid + 1}, {"lumped_hz", p.lumped_hz},
                     {"fe_mode", p.fe >= 0 ? p.fe + run.fe.n_rigid + 1 : 0}, {"fe_hz", p.fe_hz}, {"delta", p.delta},
                     {"mac", p.mac}, {"weighted_mac", p.weighted_mac}, {"cross_orthogonality", p.cross_orthogonality},
                     {"cluster", p.cluster + 1}, {"subspace_mac", p.subspace_mac}, {"pass", p.pass}, {"reason", p.reason},
                     {"causes", causes}});
    if (k < run.split.size()) {
      pairs.back()["delta_stiffness"] = number_or_null(run.split[k].stiffness);
      pairs.back()["delta_remainder"] = number_or_null(run.split[k].remainder);
    }
    if (k < run.attribution.pairs.size()) {
      const ModeAttribution& a = run.attribution.pairs[k];
      const auto deltas = [&](const std::vector<ComponentDelta>& list) {
        auto out = nlohmann::ordered_json::array();
        for (const auto& d : list) {
          out.push_back({{"component", d.component.name}});
          if (d.elements > 0) out.back()["elements"] = d.elements;
          else out.back()["ratio"] = d.ratio ? nlohmann::ordered_json(*d.ratio) : nlohmann::ordered_json(nullptr);
          out.back()["delta"] = number_or_null(d.delta);
        }
        return out;
      };
      pairs.back()["attribution"] = deltas(a.stiffness);
      pairs.back()["delta_interaction"] = number_or_null(a.interaction);
      pairs.back()["mass_distribution"] = deltas(a.mass_distribution);
    }
  }
  j["pairs"] = pairs;
  {
    const CalibratedModel& cal = run.calibrated;
    auto cal_pairs = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < cal.correlation.pairs.size(); ++k) {
      const auto& p = cal.correlation.pairs[k];
      cal_pairs.push_back({{"lumped_mode", p.lumped + cal.modes.n_rigid + 1}, {"lumped_hz", p.lumped_hz},
                           {"fe_mode", p.fe >= 0 ? p.fe + run.fe.n_rigid + 1 : 0}, {"fe_hz", p.fe_hz}, {"delta", p.delta},
                           {"mac", p.mac}, {"weighted_mac", p.weighted_mac}, {"cross_orthogonality", p.cross_orthogonality},
                           {"cluster", p.cluster + 1}, {"subspace_mac", p.subspace_mac}, {"pass", p.pass}, {"reason", p.reason},
                           {"paper_mode", cal.split[k].paper_mode >= 0 ? cal.split[k].paper_mode + run.lumped.n_rigid + 1 : 0},
                           {"delta_stiffness", number_or_null(cal.split[k].stiffness)},
                           {"delta_remainder", number_or_null(cal.split[k].remainder)},
                           {"fe_least_body_rigidity", number_or_null(cal.partner_rigidity[k])}, {"judged", static_cast<bool>(cal.judged[k])}});
    }
    j["calibrated"] = {{"pass", cal.pass}, {"summary", cal.summary}, {"band_max_hz", cal.band_max_hz},
                       {"stiffness_file", "calibrated_stiffness.toml"}, {"mesh_compliance_m_per_n", run.mesh_disc_compliance},
                       {"condensation_rigid_residual", cal.solids.rigid_residual},
                       {"refinement_residual", run.fe.calibration_residual},
                       {"mesh_cross_compliance", run.fe.gear_mesh_cross_compliance},
                       {"mesh_vector_leak", run.fe.gear_mesh_vector_leak}, {"seconds", cal.seconds}, {"pairs", cal_pairs}};
  }
  auto unpaired = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < c.unpaired_fe.size(); ++k)
    unpaired.push_back({{"fe_mode", c.unpaired_fe[k] + run.fe.n_rigid + 1},
                        {"fe_hz", run.fe.frequencies_hz(run.fe.n_rigid + c.unpaired_fe[k])}, {"why", run.unpaired_why[k]}});
  j["unpaired_fe"] = unpaired;
  auto comac = nlohmann::ordered_json::object();
  for (std::size_t r = 0; r < run.fe.coordinates.size(); ++r) comac[run.fe.coordinates[r].label] = c.comac(static_cast<Eigen::Index>(r));
  j["comac"] = comac;
  auto pictures = nlohmann::ordered_json::array();
  for (const auto& p : shape_pictures(run))
    pictures.push_back({{"file", p.file}, {"lumped_mode", p.lumped >= 0 ? nlohmann::ordered_json(p.lumped + 1) : nullptr},
                        {"fe_mode", p.fe >= 0 ? nlohmann::ordered_json(p.fe + 1) : nullptr}, {"partners", p.partners},
                        {"caption", p.caption}, {"reason", p.reason}});
  j["shape_pictures"] = pictures;
  j["warnings"] = health_warnings(run);
  return j.dump(1) + "\n";
}

std::vector<std::string> compare_report_files() {
  return {"report.html", "report.md", "correlation.json", "pairs.csv", "unpaired.csv", "comac.csv",
          "mac.csv", "weighted_mac.csv", "mac.svg", "delta_f.svg", "comac.svg", "stiffness.svg",
          "calibrated.csv", "calibrated_stiffness.toml", "attribution.csv"};
}

io::BarChartOptions delta_chart_options(double tolerance, std::vector<bool> failed) {
  io::BarChartOptions options;
  options.reference_lines = {100.0 * tolerance, -100.0 * tolerance};
  options.highlight = std::move(failed);
  options.clip = 1000.0 * tolerance;
  return options;
}

namespace {

/// The report's plots as SVG text: weighted MAC, Δf per pair, COMAC, stiffness ratios.
struct ReportPlots {
  std::string mac, delta, comac, stiffness;
};

ReportPlots report_plots(const Comparison& run) {
  const auto& c = run.correlation;
  ReportPlots plots;
  // Weighted MAC of lumped modes in the band against the FE flexible modes.
  const int rows = std::min<int>(static_cast<int>(c.pairs.size()), 100);
  const int cols = std::min<int>(static_cast<int>(c.weighted_mac.cols()), 100);
  if (rows > 0 && cols > 0) {
    Eigen::VectorXd x(cols), y(rows);
    Eigen::MatrixXd values(rows, cols);
    for (int j = 0; j < cols; ++j) x(j) = j + run.fe.n_rigid + 1;
    for (int i = 0; i < rows; ++i) {
      y(i) = c.pairs[static_cast<std::size_t>(i)].lumped + run.lumped.n_rigid + 1;
      for (int j = 0; j < cols; ++j) values(i, j) = c.weighted_mac(c.pairs[static_cast<std::size_t>(i)].lumped, j);
    }
    io::HeatMapOptions options;
    options.range = std::make_pair(0.0, 1.0);
    options.cell_values = true;
    for (int i = 0; i < rows; ++i)
      if (const int j = c.pairs[static_cast<std::size_t>(i)].fe; j >= 0 && j < cols) options.marks.emplace_back(i, j);
    plots.mac = io::heat_map_svg("Weighted MAC, lumped modes against FE modes (red outline: the pair chosen)", "FE mode",
                                 "lumped mode", "weighted MAC", x, y, values, options);
  }
  {  // every lumped mode of the band (failed red, no partner or not checked a cross), then the unpaired FE modes
    std::vector<std::string> labels;
    std::vector<bool> failed;
    std::vector<double> delta;
    for (const auto& p : c.pairs) {
      labels.push_back(std::to_string(p.lumped + run.lumped.n_rigid + 1) + " (" + f("%.0f", p.lumped_hz) + " Hz)");
      delta.push_back(p.fe >= 0 ? 100.0 * p.delta : NAN);
      failed.push_back(!p.pass);
    }
    for (int i : c.not_checked) {
      labels.push_back(std::to_string(i + run.lumped.n_rigid + 1) + " (" +
                       f("%.0f", run.lumped.frequencies_hz(i + run.lumped.n_rigid)) + " Hz) not checked");
      delta.push_back(NAN);
      failed.push_back(true);
    }
    for (int j : c.unpaired_fe) {
      labels.push_back("FE " + std::to_string(j + run.fe.n_rigid + 1) + " (" + f("%.0f", run.fe.frequencies_hz(run.fe.n_rigid + j)) +
                       " Hz) unpaired");
      delta.push_back(NAN);
      failed.push_back(false);
    }
    if (!delta.empty()) {
      plots.delta = io::bar_chart_svg("(lumped - FE) / FE: red fails, x no partner, grey x an unpaired FE mode", "delta f (%)", labels,
                                      Eigen::Map<const Eigen::VectorXd>(delta.data(), static_cast<Eigen::Index>(delta.size())),
                                      delta_chart_options(run.options.tolerance, failed));
    }
  }
  {
    std::vector<std::string> labels;
    for (const auto& co : run.fe.coordinates) labels.push_back(co.label);
    std::vector<bool> low;
    for (Eigen::Index r = 0; r < c.comac.size(); ++r) low.push_back(c.comac(r) < 0.8);
    plots.comac = io::bar_chart_svg("COMAC per lumped coordinate over the passing pairs (red: below 0.8)", "COMAC", labels, c.comac,
                                    {0.8}, low);
  }
  {  // FE / lumped per counter-shaft direction (a rigid lumped direction: a cross, its ratio is 0)
    std::vector<std::string> labels;
    std::vector<double> ratio;
    std::vector<bool> off;
    for (const auto& k : run.stiffness) {
      // "shaft1 bending": the bar chart's rotated labels show about 15 characters
      const std::string name =
          k.component.kind == Component::Kind::countershaft ? "shaft" + std::to_string(k.component.index + 1) : k.component.name;
      labels.push_back(name + " " + (k.direction == Direction::line_of_action  ? std::string("k_eff")
                                     : k.direction == Direction::body_to_teeth ? std::string()
                                                                               : std::string(to_string(k.direction))));
      ratio.push_back(k.lumped ? k.ratio : NAN);
      off.push_back(!k.lumped || std::abs(k.ratio - 1.0) > run.options.tolerance);
    }
    // Titles are centred on the plot area: about 70 characters fit.
    plots.stiffness = io::bar_chart_svg("Stiffness, FE condensed / lumped (x: rigid in the lumped model)", "FE / lumped", labels,
                                        Eigen::Map<const Eigen::VectorXd>(ratio.data(), static_cast<Eigen::Index>(ratio.size())),
                                        {1.0}, off);
  }
  return plots;
}

/// The report, one document for report.md and report.html.
io::Document report_document(const Comparison& run, const ReportPlots& plots, const std::vector<ShapePicture>& pictures) {
  using Tone = io::Document::Tone;
  const auto& c = run.correlation;
  io::Document doc("gearvib compare: " + (run.scene.title.empty() ? run.scene_path : run.scene.title));
  doc.paragraph(std::string(c.pass ? "PASS" : "FAIL") + ": " + c.summary, c.pass ? Tone::pass : Tone::fail);
  doc.paragraph(causes_summary(run), Tone::lead);
  if (const auto steps = next_step_lines(run); !steps.empty()) {
    doc.paragraph("What to do next, most frequency difference removed first:", Tone::lead);
    doc.list(steps);
  }
  if (!c.not_checked.empty())
    doc.paragraph("Not checked: lumped modes " + mode_list(run, c.not_checked) + ": " + not_checked_reason(run) + ".", Tone::fail);
  if (!c.outside_band.empty()) doc.paragraph("Outside the band, not judged: lumped modes " + mode_list(run, c.outside_band) + ".");
  doc.paragraph("FE-calibrated lumped model: " + run.calibrated.summary, run.calibrated.pass ? Tone::pass : Tone::fail);
  doc.list(split_lines(run));
  doc.heading(2, "What each model assumes");
  doc.table(assumptions_table(run));
  if (const Table stiff = stiffness_table(run); !stiff.rows.empty()) {
    doc.heading(2, "Stiffness, FE condensed onto the lumped coordinates against the lumped model");
    doc.table(stiff);
    doc.figure("stiffness.svg", "stiffness", plots.stiffness);
  }
  if (const Table attribution = attribution_table(run, false); !attribution.rows.empty()) {
    doc.heading(2, "Attribution of the failed modes, by substitution");
    doc.paragraph("Each FE component put into the paper's lumped model alone, the model solved again and the mode followed by its "
                  "shape: the share of delta f it carries, (f_paper - f_substituted) / f_FE, and its FE / lumped stiffness along the "
                  "mode's own deformation. The shares, the interaction and the remainder add up to delta f.");
    doc.table(attribution);
    doc.files({"attribution.csv", "correlation.json"});
  }
  doc.paragraph("Scene: " + run.scene_path + ". Criteria: weighted MAC >= " + f("%g", run.options.mac_floor) +
                " (mass-weighted with the lumped masses and inertias), |f_lumped - f_FE| / f_FE <= " +
                f("%g", 100.0 * run.options.tolerance) + " %, for every lumped flexible mode " +
                (c.band_min_hz > 0.0 ? "from " + f("%.0f", c.band_min_hz) + " " : std::string()) + "up to " + f("%.0f Hz", c.band_max_hz) +
                "; close modes (within " + f("%g", 100.0 * run.options.cluster_gap) + " %) are compared as subspaces (principal angles).");
  doc.heading(2, "FE-calibrated lumped model");
  doc.paragraph(calibration_note(run));
  doc.table(calibrated_table(run, false));
  doc.files({"calibrated.csv", "calibrated_stiffness.toml"});
  doc.heading(2, "Models");
  doc.table(settings_table(run));
  doc.heading(2, "Numerical health");
  const auto warnings = health_warnings(run);
  if (warnings.empty()) doc.paragraph("All residuals, orthogonality errors and rigid-body counts are within tolerance.");
  for (const auto& w : warnings) doc.paragraph("warning: " + w, Tone::fail);
  if (const std::string note = unused_modes_note(run); !note.empty()) doc.paragraph(note);
  doc.heading(2, "Paired modes");
  doc.table(pairs_table(run, false));
  doc.files({"pairs.csv", "correlation.json"});
  doc.heading(2, "FE modes without a lumped partner");
  if (const Table unpaired = unpaired_table(run); unpaired.rows.empty())
    doc.paragraph("None in the band.");
  else
    doc.table(unpaired);
  doc.heading(2, "Weighted MAC");
  doc.figure("mac.svg", "MAC", plots.mac);
  doc.files({"weighted_mac.csv", "mac.csv"});
  doc.heading(2, "Frequency difference");
  doc.figure("delta_f.svg", "delta f", plots.delta);
  doc.heading(2, "COMAC");
  doc.figure("comac.svg", "COMAC", plots.comac);
  doc.table(comac_table(run));
  doc.files({"comac.csv"});
  if (!pictures.empty()) {
    doc.heading(2, "Mode shapes of the failed pairs and the unpaired FE modes");
    for (const auto& p : pictures) {
      doc.paragraph(p.reason, Tone::plain, p.caption);
      doc.figure(p.file, p.caption);
    }
  }
  return doc;
}


}  // namespace

const char* report_style() {
  return
    "body{font-family:sans-serif;margin:2em auto;max-width:1200px;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:13px}"
    "td,th{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}th{background:#eee}tr.bad td{background:#fde0e0}tr.note td{background:#fff3d6}"
    ".causes{font-size:15px}.verdict{font-size:20px;font-weight:bold;padding:.5em;border-radius:4px}.pass{background:#dff3df}.fail{background:#fde0e0}"
    "svg{max-width:100%;height:auto;border:1px solid #eee}";
}

void write_compare_report(const Comparison& run, const std::string& dir) {
  namespace fs = std::filesystem;
  const auto& c = run.correlation;
  const auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  const std::vector<std::string> inputs{run.scene_path};
  const ReportPlots plots = report_plots(run);
  io::write_output(path("stiffness.svg"), plots.stiffness, inputs);
  io::write_output(path("mac.svg"), plots.mac, inputs);
  io::write_output(path("delta_f.svg"), plots.delta, inputs);
  io::write_output(path("comac.svg"), plots.comac, inputs);
  io::write_output(path("pairs.csv"), pairs_table(run, true).csv(), inputs);
  io::write_output(path("unpaired.csv"), unpaired_table(run).csv(), inputs);
  io::write_output(path("comac.csv"), comac_table(run).csv(), inputs);
  io::write_output(path("mac.csv"), matrix_csv(c.mac, run.lumped.n_rigid + 1, run.fe.n_rigid + 1), inputs);
  io::write_output(path("weighted_mac.csv"), matrix_csv(c.weighted_mac, run.lumped.n_rigid + 1, run.fe.n_rigid + 1), inputs);
  io::write_output(path("correlation.json"), correlation_json(run), inputs);
  io::write_output(path("calibrated.csv"), calibrated_table(run, true).csv(), inputs);
  io::write_output(path("attribution.csv"), attribution_table(run, true).csv(), inputs);
  io::write_output(path("calibrated_stiffness.toml"), lumped::calibration_text(run.calibrated.calibration), inputs);
  const auto pictures = shape_pictures(run);
  write_shape_pictures(run, pictures, dir, inputs);
  const io::Document doc = report_document(run, plots, pictures);
  io::write_output(path("report.md"), doc.markdown(), inputs);
  io::write_output(path("report.html"), doc.html(report_style()), inputs);
}

}  // namespace gearvib::studies
