#include "convergence_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../gearvib/commands.hpp"
#include "compare_report.hpp"
#include "gearvib/compare/correlate.hpp"
#include "gearvib/compare/richardson.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_convergence_command(CLI::App& app, ConvergenceOptions& o) {
  auto* cmd = app.add_subcommand("convergence", "FE frequencies on a ladder of mesh sizes and orders against their "
                                                "Richardson limit, with the lumped model: error against run time");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--sizes", o.sizes, "element sizes, m (default: 2, 1.41, 1 x the scene's)")
      ->delimiter(',')->check(CLI::PositiveNumber);
  cmd->add_option("--orders", o.orders, "element orders (default 1,2)")->delimiter(',')->check(CLI::IsMember({1, 2}));
  cmd->add_option("--modes", o.modes, "first flexible modes to measure (default 6)")->check(CLI::Range(1, 200));
  cmd->add_option("--out", o.out, "folder for convergence.csv, .json, .md and .svg (default convergence)");
  cmd->add_flag("-q,--quiet", o.quiet, "no progress");
}

namespace {

struct Run {
  int order = 2;
  double h = 0.0;      ///< the element size asked of Gmsh
  double h_rep = 0.0;  ///< representative size (mesh volume / cells)^(1/3): what Richardson uses
  double seconds = 0.0, peak_mb = 0.0;
  int dofs = 0, cells = 0;
  compare::ModeSet flexible;  ///< fitted shapes and frequencies of the flexible modes
  std::vector<int> match;     ///< per reference mode: index into flexible, −1 none
  std::vector<double> match_mac;  ///< its weighted MAC (or cluster subspace MAC)
  double max_residual = 0.0, orthogonality = 0.0;
  int n_rigid = 0, expected_rigid = -1;
  std::string name;                   ///< "P2, h = 0.01 m", for messages
  std::vector<std::string> warnings;  ///< numerical health outside its tolerance
};

/// The flexible modes as a ModeSet without rigid modes.
compare::ModeSet flexible_set(const Eigen::VectorXd& hz, const Eigen::MatrixXd& shapes, int n_rigid) {
  compare::ModeSet s;
  s.frequencies_hz = hz.tail(hz.size() - n_rigid);
  s.shapes = shapes.rightCols(shapes.cols() - n_rigid);
  return s;
}

/// Appends (x, max(y, 1e-12)) to a log-log series (an exact zero would drop off the plot).
void add_point(io::Series& s, double x, double y) {
  s.x.conservativeResize(s.x.size() + 1);
  s.y.conservativeResize(s.y.size() + 1);
  s.x(s.x.size() - 1) = x;
  s.y(s.y.size() - 1) = std::max(y, 1e-12);
}

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

int run_convergence(const ConvergenceOptions& o) {
  const auto progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib convergence: " << line << std::endl;
  };
  const lumped::Scene scene = io::read_scene(o.scene);
  if (scene.fem.mesh_file)
    throw io::InputError(o.scene + ": [fem] mesh_file = " + *scene.fem.mesh_file +
                         ": convergence refines the mesh it generates from the scene; a mesh file is one fixed mesh "
                         "(solve meshes of several sizes with 'gearvib fem --mesh' instead)");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) throw io::InputError(o.out + ": the output folder is a file");
  fs::create_directories(o.out, ec);
  if (ec) throw io::InputError(o.out + ": cannot create the output folder: " + ec.message());
  const std::vector<std::string> inputs{o.scene};
  const auto out = [&](const char* name) { return (fs::path(o.out) / name).string(); };
  for (const char* name : {"convergence.csv", "convergence.json", "convergence.md", "convergence.svg", "convergence_modes.svg"})
    io::check_output_path(out(name), inputs);

  const fem::Layout layout = fem::make_layout(scene, o.scene);
  const double h0 = scene.fem.element_size.value_or(layout.default_element_size());
  std::vector<double> sizes = o.sizes.empty() ? std::vector<double>{2.0 * h0, std::sqrt(2.0) * h0, h0} : o.sizes;
  std::sort(sizes.rbegin(), sizes.rend());
  std::vector<int> orders = o.orders;
  std::sort(orders.begin(), orders.end());
  orders.erase(std::unique(orders.begin(), orders.end()), orders.end());
  for (int order : orders)  // a size that cannot fit stops the run before the ladder starts
    for (double h : sizes) fem::check_mesh_fits(layout, h, order, o.scene);

  // ---- the lumped model, timed over repeated solves (one takes about a millisecond)
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const lumped::System system = lumped::assemble(train);
  const lumped::ModalResult lumped_modes = lumped::solve_modes(system);
  if (!report_modal_status(lumped_modes, o.scene)) return kExitFailure;
  const std::vector<std::string> lumped_warnings = lumped_health_warnings(lumped_modes);
  double lumped_seconds = 0.0;
  {
    const int repeats = 20;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < repeats; ++k) lumped::solve_modes(lumped::assemble(lumped::make_gear_train(scene)));
    lumped_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
  }
  const Eigen::MatrixXd w = lumped::assemble_springs(train).mass.asDiagonal();

  // ---- the FE ladder, after one untimed solve of its cheapest run (the first solve of a process
  //      pays for loading and initialising the libraries)
  {
    lumped::Scene s = scene;
    s.fem.order = orders.front();
    s.fem.element_size = sizes.front();
    s.fem.modes = 1;
    fem::SolveOptions so;
    so.modes = 1;
    fem::solve(fem::make_problem(s, fem::scene_mesh(s, o.scene), o.scene), so);
  }
  std::vector<Run> runs;
  for (int order : orders)
    for (double h : sizes) {
      lumped::Scene s = scene;
      s.fem.order = order;
      s.fem.element_size = h;
      s.fem.modes = o.modes + 4;
      const auto t0 = std::chrono::steady_clock::now();
      fem::MeshData mesh = fem::scene_mesh(s, o.scene);
      double volume = 0.0;
      for (int c = 0; c < mesh.n_cells(); ++c) volume += std::abs(fem::signed_volume(mesh, c));
      const int cells = mesh.n_cells();
      fem::SolveOptions so;
      so.modes = s.fem.modes;
      const std::string name = "P" + std::to_string(order) + ", h = " + g(h) + " m";
      const std::string run_name =
          "run " + std::to_string(runs.size() + 1) + " of " + std::to_string(orders.size() * sizes.size()) + ", " + name;
      so.progress = [&](const std::string& line) { progress(run_name + ": " + line); };
      const fem::Solution sol = fem::solve(fem::make_problem(s, std::move(mesh), o.scene), so);
      Run r;
      r.order = order;
      r.h = h;
      r.name = name;
      r.cells = cells;
      r.h_rep = std::cbrt(volume / std::max(cells, 1));
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto& c : sol.costs) r.peak_mb = std::max(r.peak_mb, c.peak_rss_mb);
      r.dofs = sol.n_dofs;
      if (sol.status == fem::Status::failed) {
        std::cerr << "gearvib: error: " << o.scene << ": FE solve P" << order << " h = " << h << " failed: " << sol.message << "\n";
        return kExitFailure;
      }
      r.flexible = flexible_set(sol.frequencies_hz, sol.fitted, sol.n_rigid);
      r.max_residual = sol.max_residual;
      r.orthogonality = sol.orthogonality;
      r.n_rigid = sol.n_rigid;
      r.expected_rigid = sol.expected_rigid;
      r.warnings = fe_health_warnings(sol);
      const auto& hz = r.flexible.frequencies_hz;
      progress(run_name + ": " + std::to_string(r.dofs) + " coordinates, " +
               g(r.seconds) + " s, first flexible " + g(hz.size() ? hz(0) : 0.0) + " Hz");
      for (const auto& w : r.warnings) std::cerr << "gearvib convergence: warning: " << name << ": " << w << "\n";
      runs.push_back(r);
    }

  // ---- match every run's modes to the reference (highest order, finest size) as compare pairs
  //      them: optimal assignment on 1 − weighted MAC, clusters as subspaces, the MAC floor
  compare::CorrelationOptions co;
  co.band_max_hz = std::numeric_limits<double>::max();
  co.tolerance = std::numeric_limits<double>::max();  // pair by shape alone: the error is what we measure
  const auto partners = [&](const compare::ModeSet& a, const compare::ModeSet& b, std::vector<int>& match,
                            std::vector<double>& match_mac) {
    match.assign(static_cast<std::size_t>(a.shapes.cols()), -1);
    match_mac.assign(match.size(), 0.0);
    for (const auto& p : compare::correlate(a, b, w, co).pairs) {
      match[static_cast<std::size_t>(p.lumped)] = p.fe;
      match_mac[static_cast<std::size_t>(p.lumped)] = p.cluster >= 0 ? std::max(p.weighted_mac, p.subspace_mac) : p.weighted_mac;
    }
  };
  const Run& ref = runs.back();
  const int k_modes = std::min<int>(o.modes, static_cast<int>(ref.flexible.frequencies_hz.size()));
  compare::ModeSet reference;
  reference.frequencies_hz = ref.flexible.frequencies_hz.head(k_modes);
  reference.shapes = ref.flexible.shapes.leftCols(k_modes);
  for (Run& r : runs) partners(reference, r.flexible, r.match, r.match_mac);
  const auto hz_of = [](const Run& r, int i) {
    const int m = r.match[static_cast<std::size_t>(i)];
    return m >= 0 ? r.flexible.frequencies_hz(m) : NAN;
  };

  // ---- the Richardson limit from the three finest sizes of the highest order, on the
  //      representative sizes (Gmsh's size field saturates on thin features: the asked h is not
  //      the mesh's h); a mode without partner in one of them takes the finest run's value
  const int top = orders.back();
  std::vector<const Run*> ladder;
  for (const Run& r : runs)
    if (r.order == top) ladder.push_back(&r);
  std::vector<compare::Extrapolation> limit(static_cast<std::size_t>(k_modes));
  std::vector<std::string> limit_note(static_cast<std::size_t>(k_modes));
  const int nl = static_cast<int>(ladder.size());
  const bool can_extrapolate = nl >= 3 && ladder[nl - 3]->h_rep > ladder[nl - 2]->h_rep && ladder[nl - 2]->h_rep > ladder[nl - 1]->h_rep;
  for (int i = 0; i < k_modes; ++i) {
    auto& l = limit[static_cast<std::size_t>(i)];
    auto& note = limit_note[static_cast<std::size_t>(i)];
    if (!can_extrapolate) {
      l = {ref.flexible.frequencies_hz(i), 0.0, false};
      note = "finest run";
      continue;
    }
    const double h[3] = {ladder[nl - 3]->h_rep, ladder[nl - 2]->h_rep, ladder[nl - 1]->h_rep};
    const double f[3] = {hz_of(*ladder[nl - 3], i), hz_of(*ladder[nl - 2], i), hz_of(*ladder[nl - 1], i)};
    if (std::isnan(f[0]) || std::isnan(f[1])) {
      l = {f[2], 0.0, false};
      note = "finest run (no partner on a coarser size)";
      continue;
    }
    l = compare::richardson(h, f, 2.0);
    note = l.observed ? g(l.order) : g(l.order) + " (assumed)";
  }

  // ---- the lumped model against the same limit (its partner of each reference mode)
  const compare::ModeSet all_lumped = lumped_mode_set(system, lumped_modes, lumped::assemble_springs(train).full_coordinates);
  const compare::ModeSet lumped_set = flexible_set(all_lumped.frequencies_hz, all_lumped.shapes, all_lumped.n_rigid);
  std::vector<double> lumped_hz(static_cast<std::size_t>(k_modes), NAN), lumped_mac(lumped_hz.size(), NAN);
  {
    std::vector<int> match;
    std::vector<double> match_mac;
    partners(reference, lumped_set, match, match_mac);
    for (int i = 0; i < k_modes; ++i)
      if (match[static_cast<std::size_t>(i)] >= 0) {
        lumped_hz[static_cast<std::size_t>(i)] = lumped_set.frequencies_hz(match[static_cast<std::size_t>(i)]);
        lumped_mac[static_cast<std::size_t>(i)] = match_mac[static_cast<std::size_t>(i)];
      }
  }

  // ---- tables, plot
  const auto error = [&](double hz, int i) {
    return (hz - limit[static_cast<std::size_t>(i)].limit) / limit[static_cast<std::size_t>(i)].limit;
  };
  std::ostringstream csv, md;
  csv << "model,order,element_size_m,representative_size_m,cells,coordinates,seconds,peak_rss_mb,mode,frequency_hz,"
         "weighted_mac,limit_hz,relative_error\n";
  md << "# gearvib convergence: " << (scene.title.empty() ? o.scene : scene.title) << "\n\n"
     << "Scene `" << o.scene << "`. Limit of each of the first " << k_modes << " flexible modes: Richardson extrapolation "
     << "of the P" << top << " frequencies on the three finest sizes (representative size (V / cells)^(1/3))"
     << (can_extrapolate ? "" : "; fewer than three decreasing sizes, so the finest run stands for the limit")
     << ". Modes are matched to the finest P" << top << " run by weighted MAC >= " << g(co.mac_floor)
     << " (clusters closer than " << g(100.0 * co.cluster_gap) << " % as subspaces). Errors are (f - limit) / limit.\n\n"
     << "| mode | limit (Hz) | order p | lumped (Hz) | weighted MAC | lumped error |\n| --- | --- | --- | --- | --- | --- |\n";
  for (int i = 0; i < k_modes; ++i) {
    const double lh = lumped_hz[static_cast<std::size_t>(i)];
    md << "| " << i + 1 << " | " << g(limit[static_cast<std::size_t>(i)].limit) << " | " << limit_note[static_cast<std::size_t>(i)]
       << " | " << (std::isnan(lh) ? std::string("no partner") : g(lh)) << " | "
       << (std::isnan(lh) ? std::string("-") : g(lumped_mac[static_cast<std::size_t>(i)])) << " | "
       << (std::isnan(lh) ? std::string("-") : g(error(lh, i))) << " |\n";
  }
  md << "\n| model | h asked (m) | h representative (m) | cells | coordinates | run time (s) | peak memory (MB) | max |error|, first "
     << k_modes << " modes | modes without partner |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  auto j = nlohmann::ordered_json::object();
  j["scene"] = o.scene;
  j["modes"] = k_modes;
  j["mac_floor"] = co.mac_floor;
  auto limits = nlohmann::ordered_json::array();
  for (int i = 0; i < k_modes; ++i)
    limits.push_back({{"mode", i + 1}, {"limit_hz", limit[static_cast<std::size_t>(i)].limit},
                      {"order", limit[static_cast<std::size_t>(i)].order}, {"observed", limit[static_cast<std::size_t>(i)].observed},
                      {"note", limit_note[static_cast<std::size_t>(i)]}});
  j["limits"] = limits;
  auto jruns = nlohmann::ordered_json::array();
  std::map<int, io::Series> series;
  for (const Run& r : runs) {
    double worst = 0.0;
    int unmatched = 0;
    std::vector<double> hz, err;
    for (int i = 0; i < k_modes; ++i) {
      const double f = hz_of(r, i);
      hz.push_back(f);
      err.push_back(error(f, i));
      if (std::isnan(f)) ++unmatched;
      else worst = std::max(worst, std::abs(error(f, i)));
      csv << "fem," << r.order << "," << g(r.h) << "," << g(r.h_rep) << "," << r.cells << "," << r.dofs << "," << g(r.seconds) << ","
          << g(r.peak_mb) << "," << i + 1 << "," << g(f) << "," << g(r.match_mac[static_cast<std::size_t>(i)]) << ","
          << g(limit[static_cast<std::size_t>(i)].limit) << "," << g(error(f, i)) << "\n";
    }
    md << "| FE P" << r.order << " | " << g(r.h) << " | " << g(r.h_rep) << " | " << r.cells << " | " << r.dofs << " | " << g(r.seconds)
       << " | " << g(r.peak_mb) << " | " << g(worst) << " | " << unmatched << " |\n";
    jruns.push_back({{"order", r.order}, {"element_size_m", r.h}, {"representative_size_m", r.h_rep}, {"cells", r.cells},
                     {"coordinates", r.dofs}, {"seconds", r.seconds}, {"peak_rss_mb", r.peak_mb}, {"frequencies_hz", hz},
                     {"weighted_mac", r.match_mac}, {"relative_errors", err}, {"max_abs_relative_error", worst},
                     {"modes_without_partner", unmatched}, {"max_residual", r.max_residual},
                     {"orthogonality_error", r.orthogonality}, {"rigid_body_modes", r.n_rigid},
                     {"expected_rigid_body_modes", r.expected_rigid}, {"warnings", r.warnings}});
    auto& sr = series[r.order];
    sr.label = "FE P" + std::to_string(r.order) + " (h = " + g(sizes.front()) + " ... " + g(sizes.back()) + " m)";
    if (unmatched == k_modes) continue;
    add_point(sr, r.seconds, worst);
  }
  double lumped_worst = 0.0;
  int lumped_unpaired = 0;
  std::vector<double> lumped_err;
  for (int i = 0; i < k_modes; ++i) {
    const double lh = lumped_hz[static_cast<std::size_t>(i)];
    lumped_err.push_back(error(lh, i));
    if (std::isnan(lh)) {
      ++lumped_unpaired;
      continue;
    }
    lumped_worst = std::max(lumped_worst, std::abs(error(lh, i)));
    csv << "lumped,,,,," << system.n_dofs() << "," << g(lumped_seconds) << ",," << i + 1 << "," << g(lh) << ","
        << g(lumped_mac[static_cast<std::size_t>(i)]) << "," << g(limit[static_cast<std::size_t>(i)].limit) << "," << g(error(lh, i)) << "\n";
  }
  md << "| lumped | - | - | - | " << system.n_dofs() << " | " << g(lumped_seconds) << " | - | " << g(lumped_worst) << " | "
     << lumped_unpaired << " |\n";
  md << "\nThe maximum is over the modes with a partner; a mode without one (weighted MAC below the floor: "
        "a mode the run does not resolve, or one the lumped model cannot represent) is counted in the last column.\n"
     << "\n![error against run time](convergence.svg)\n\n![error of each mode against run time](convergence_modes.svg)\n";
  {
    double worst_residual = lumped_modes.max_residual, worst_orthogonality = lumped_modes.orthogonality_error;
    std::vector<std::string> warnings;
    for (const auto& w : lumped_warnings) warnings.push_back(w);
    for (const Run& r : runs) {
      worst_residual = std::max(worst_residual, r.max_residual);
      worst_orthogonality = std::max(worst_orthogonality, r.orthogonality);
      for (const auto& w : r.warnings) warnings.push_back(r.name + ": " + w);
    }
    md << "\n## Numerical health\n\nLargest relative residual " << g(worst_residual) << ", largest |Phi^T M Phi - I| "
       << g(worst_orthogonality) << " over all runs; rigid-body modes: lumped " << lumped_modes.n_rigid << ", FE "
       << runs.front().n_rigid << " (structure " << runs.front().expected_rigid << ").\n";
    if (warnings.empty()) md << "All within tolerance (lumped 1e-10, FE 1e-8, rigid counts as the structure's).\n";
    for (const auto& w : warnings) md << "\n- warning: " << w;
    if (!warnings.empty()) md << "\n";
  }
  j["runs"] = jruns;
  j["lumped"] = {{"coordinates", system.n_dofs()}, {"seconds", lumped_seconds}, {"frequencies_hz", lumped_hz},
                 {"weighted_mac", lumped_mac}, {"relative_errors", lumped_err}, {"max_abs_relative_error", lumped_worst},
                 {"modes_without_partner", lumped_unpaired}, {"max_residual", lumped_modes.max_residual},
                 {"orthogonality_error", lumped_modes.orthogonality_error}, {"rigid_body_modes", lumped_modes.n_rigid},
                 {"warnings", lumped_warnings}};
  std::vector<io::Series> plot;
  for (auto& [order, sr] : series)
    if (sr.x.size()) plot.push_back(sr);
  if (lumped_unpaired < k_modes) {
    io::Series lp;
    lp.label = "lumped (" + std::to_string(system.n_dofs()) + " coordinates)";
    add_point(lp, lumped_seconds, lumped_worst);
    plot.push_back(lp);
  }
  io::PlotOptions po;
  po.log_x = po.log_y = po.markers = true;
  const std::string svg = io::line_plot_svg("Max relative frequency error of the first " + std::to_string(k_modes) +
                                                " flexible modes against run time",
                                            "run time (s)", "max |relative error|", plot, po);
  // Per mode: the error of every order's runs (highest order solid, lower dashed) and the
  // lumped model's (a square at its run time), one colour per mode.
  std::vector<io::Series> per_mode;
  const int shown = std::min(k_modes, 10);
  for (int i = 0; i < shown; ++i) {
    for (int order : orders) {
      io::Series sr;
      sr.colour = i;
      sr.dashed = order != top;
      if (order == top) sr.label = "mode " + std::to_string(i + 1) + " (" + g(limit[static_cast<std::size_t>(i)].limit) + " Hz)";
      for (const Run& r : runs) {
        const double f = hz_of(r, i);
        if (r.order != order || std::isnan(f)) continue;
        add_point(sr, r.seconds, std::abs(error(f, i)));
      }
      per_mode.push_back(sr);
    }
    const double lh = lumped_hz[static_cast<std::size_t>(i)];
    if (std::isnan(lh)) continue;
    io::Series lp;
    lp.colour = i;
    lp.line = false;
    lp.square = true;
    add_point(lp, lumped_seconds, std::abs(error(lh, i)));
    per_mode.push_back(lp);
  }
  {  // legend entries for the line styles
    io::Series key;
    key.colour = 7;
    key.label = "FE P" + std::to_string(top);
    per_mode.push_back(key);
    if (orders.size() > 1) {
      key.dashed = true;
      key.label = "FE P" + std::to_string(orders.front()) + (orders.size() > 2 ? " ... lower orders" : "");
      per_mode.push_back(key);
    }
    key.line = false;
    key.square = true;
    key.label = "lumped";
    per_mode.push_back(key);
  }
  const std::string svg_modes =
      io::line_plot_svg("Relative frequency error of each mode against run time", "run time (s)", "|relative error|", per_mode, po);
  io::write_output(out("convergence.csv"), csv.str(), inputs);
  io::write_output(out("convergence.json"), j.dump(1) + "\n", inputs);
  io::write_output(out("convergence.md"), md.str(), inputs);
  io::write_output(out("convergence.svg"), svg, inputs);
  io::write_output(out("convergence_modes.svg"), svg_modes, inputs);
  std::cout << md.str();
  return kExitSuccess;
}

}  // namespace gearvib::app
