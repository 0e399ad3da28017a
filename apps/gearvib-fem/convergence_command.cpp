#include "convergence_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../gearvib/commands.hpp"
#include "gearvib/compare/assignment.hpp"
#include "gearvib/compare/correlate.hpp"
#include "gearvib/compare/mac.hpp"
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
  double h = 0.0, seconds = 0.0, peak_mb = 0.0;
  int dofs = 0;
  Eigen::VectorXd hz;      ///< flexible frequencies
  Eigen::MatrixXd shapes;  ///< fitted, flexible
  std::vector<int> match;  ///< per reference mode: index into hz, −1 none
};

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
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) throw io::InputError(o.out + ": the output folder is a file");
  fs::create_directories(o.out, ec);
  if (ec) throw io::InputError(o.out + ": cannot create the output folder: " + ec.message());
  const std::vector<std::string> inputs{o.scene};
  const auto out = [&](const char* name) { return (fs::path(o.out) / name).string(); };
  for (const char* name : {"convergence.csv", "convergence.json", "convergence.md", "convergence.svg"})
    io::check_output_path(out(name), inputs);

  const fem::Layout layout = fem::make_layout(scene, o.scene);
  const double h0 = scene.fem.element_size.value_or(layout.default_element_size());
  std::vector<double> sizes = o.sizes.empty() ? std::vector<double>{2.0 * h0, std::sqrt(2.0) * h0, h0} : o.sizes;
  std::sort(sizes.rbegin(), sizes.rend());
  std::vector<int> orders = o.orders;
  std::sort(orders.begin(), orders.end());
  orders.erase(std::unique(orders.begin(), orders.end()), orders.end());

  // ---- the lumped model, timed over repeated solves (one takes about a millisecond)
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const lumped::System system = lumped::assemble(train);
  const lumped::ModalResult lumped_modes = lumped::solve_modes(system);
  if (!report_modal_status(lumped_modes, o.scene)) return kExitFailure;
  double lumped_seconds = 0.0;
  {
    const int repeats = 20;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < repeats; ++k) lumped::solve_modes(lumped::assemble(lumped::make_gear_train(scene)));
    lumped_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
  }
  const Eigen::MatrixXd w = lumped::assemble_springs(train).mass.asDiagonal();

  // ---- the FE ladder
  std::vector<Run> runs;
  for (int order : orders)
    for (double h : sizes) {
      lumped::Scene s = scene;
      s.fem.order = order;
      s.fem.element_size = h;
      s.fem.modes = o.modes + 4;
      const auto t0 = std::chrono::steady_clock::now();
      fem::MeshData mesh = fem::scene_mesh(s, o.scene);
      fem::SolveOptions so;
      so.modes = s.fem.modes;
      const fem::Solution sol = fem::solve(fem::make_problem(s, std::move(mesh), o.scene), so);
      Run r;
      r.order = order;
      r.h = h;
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto& c : sol.costs) r.peak_mb = std::max(r.peak_mb, c.peak_rss_mb);
      r.dofs = sol.n_dofs;
      if (sol.status == fem::Status::failed) {
        std::cerr << "gearvib: error: " << o.scene << ": FE solve P" << order << " h = " << h << " failed: " << sol.message << "\n";
        return kExitFailure;
      }
      r.hz = sol.frequencies_hz.tail(sol.n_modes() - sol.n_rigid);
      r.shapes = sol.fitted.rightCols(sol.n_modes() - sol.n_rigid);
      progress("P" + std::to_string(order) + ", h = " + g(h) + " m: " + std::to_string(r.dofs) + " coordinates, " +
               g(r.seconds) + " s, first flexible " + g(r.hz.size() ? r.hz(0) : 0.0) + " Hz");
      runs.push_back(r);
    }

  // ---- match every run's modes to the reference (highest order, finest size) by weighted MAC
  const Run& ref = runs.back();
  const int k_modes = std::min<int>(o.modes, static_cast<int>(ref.hz.size()));
  for (Run& r : runs) {
    const Eigen::MatrixXd m = compare::mac(ref.shapes.leftCols(k_modes), r.shapes, w);
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(k_modes, std::max<int>(static_cast<int>(r.hz.size()), k_modes), 2.0);
    for (int i = 0; i < k_modes; ++i)
      for (int j = 0; j < r.hz.size(); ++j)
        cost(i, j) = 1.0 - m(i, j) + 1e-3 * std::min(1.0, std::abs(r.hz(j) - ref.hz(i)) / ref.hz(i));
    const auto a = compare::min_cost_assignment(cost);
    r.match.assign(static_cast<std::size_t>(k_modes), -1);
    for (int i = 0; i < k_modes; ++i)
      if (a[i] < r.hz.size()) r.match[static_cast<std::size_t>(i)] = a[i];
  }

  // ---- the Richardson limit from the three finest sizes of the highest order
  const int top = orders.back();
  std::vector<const Run*> ladder;
  for (const Run& r : runs)
    if (r.order == top) ladder.push_back(&r);
  std::vector<compare::Extrapolation> limit(static_cast<std::size_t>(k_modes));
  const bool can_extrapolate = ladder.size() >= 3;
  for (int i = 0; i < k_modes; ++i) {
    if (!can_extrapolate) {
      limit[static_cast<std::size_t>(i)] = {ref.hz(i), 0.0, false};
      continue;
    }
    const Run* a = ladder[ladder.size() - 3];
    const Run* b = ladder[ladder.size() - 2];
    const Run* c = ladder[ladder.size() - 1];
    const double h[3] = {a->h, b->h, c->h};
    const double f[3] = {a->hz(a->match[static_cast<std::size_t>(i)]), b->hz(b->match[static_cast<std::size_t>(i)]), c->hz(i)};
    limit[static_cast<std::size_t>(i)] = compare::richardson(h, f, 2.0);
  }

  // ---- the lumped model against the same limit (its partner of each reference mode)
  compare::ModeSet lumped_set, fe_set;
  {
    const Eigen::MatrixXd full = lumped::expand(system, lumped_modes.shapes);
    std::map<std::string, int> row_of;
    for (int r = 0; r < system.n_full_dofs(); ++r) row_of[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
    const auto labels = lumped::assemble_springs(train).full_coordinates;
    lumped_set.shapes.resize(static_cast<Eigen::Index>(labels.size()), full.cols());
    for (std::size_t r = 0; r < labels.size(); ++r) lumped_set.shapes.row(static_cast<Eigen::Index>(r)) = full.row(row_of.at(labels[r].label));
    lumped_set.frequencies_hz = lumped_modes.frequencies_hz;
    lumped_set.n_rigid = lumped_modes.n_rigid;
    fe_set.frequencies_hz.resize(k_modes + 1);
    fe_set.frequencies_hz << 0.0, ref.hz.head(k_modes);
    fe_set.shapes.resize(ref.shapes.rows(), k_modes + 1);
    fe_set.shapes << Eigen::VectorXd::Zero(ref.shapes.rows()), ref.shapes.leftCols(k_modes);
    fe_set.n_rigid = 1;
  }
  compare::CorrelationOptions co;
  co.band_max_hz = 1e300;
  co.tolerance = 1.0;  // pair by shape alone here; the error is what we measure
  const compare::Correlation corr = compare::correlate(lumped_set, fe_set, w, co);
  std::vector<double> lumped_hz(static_cast<std::size_t>(k_modes), NAN);
  for (const auto& p : corr.pairs)
    if (p.fe >= 0 && p.weighted_mac >= co.mac_floor) lumped_hz[static_cast<std::size_t>(p.fe)] = p.lumped_hz;

  // ---- tables, plot
  const auto error = [&](double hz, int i) { return std::abs(hz - limit[static_cast<std::size_t>(i)].limit) / limit[static_cast<std::size_t>(i)].limit; };
  std::ostringstream csv, md;
  csv << "model,order,element_size_m,coordinates,seconds,peak_rss_mb,mode,frequency_hz,limit_hz,relative_error\n";
  md << "# gearvib convergence: " << (scene.title.empty() ? o.scene : scene.title) << "\n\n"
     << "Limit: Richardson extrapolation of the P" << top << " frequencies on the three finest sizes"
     << (can_extrapolate ? "" : " (fewer than three sizes: the finest run stands for the limit)") << ".\n\n"
     << "| mode | limit (Hz) | order p | lumped (Hz) | lumped error |\n| --- | --- | --- | --- | --- |\n";
  for (int i = 0; i < k_modes; ++i) {
    const auto& l = limit[static_cast<std::size_t>(i)];
    const double lh = lumped_hz[static_cast<std::size_t>(i)];
    md << "| " << i + 1 << " | " << g(l.limit) << " | " << (l.observed ? g(l.order) : g(l.order) + " (assumed)") << " | "
       << (std::isnan(lh) ? std::string("no partner") : g(lh)) << " | " << (std::isnan(lh) ? std::string("-") : g(error(lh, i))) << " |\n";
  }
  md << "\n| model | h (m) | coordinates | run time (s) | peak memory (MB) | max error, first " << k_modes << " modes |\n| --- | --- | --- | --- | --- | --- |\n";
  auto j = nlohmann::ordered_json::object();
  j["scene"] = o.scene;
  j["modes"] = k_modes;
  auto limits = nlohmann::ordered_json::array();
  for (int i = 0; i < k_modes; ++i)
    limits.push_back({{"mode", i + 1}, {"limit_hz", limit[static_cast<std::size_t>(i)].limit},
                      {"order", limit[static_cast<std::size_t>(i)].order}, {"observed", limit[static_cast<std::size_t>(i)].observed}});
  j["limits"] = limits;
  auto jruns = nlohmann::ordered_json::array();
  std::map<int, io::Series> series;
  for (const Run& r : runs) {
    double worst = 0.0;
    std::vector<double> hz;
    for (int i = 0; i < k_modes; ++i) {
      const int m = r.match[static_cast<std::size_t>(i)];
      const double f = m >= 0 ? r.hz(m) : NAN;
      hz.push_back(f);
      worst = std::max(worst, std::isnan(f) ? 1.0 : error(f, i));
      csv << "fem,P" << r.order << "," << g(r.h) << "," << r.dofs << "," << g(r.seconds) << "," << g(r.peak_mb) << "," << i + 1
          << "," << g(f) << "," << g(limit[static_cast<std::size_t>(i)].limit) << "," << g(error(f, i)) << "\n";
    }
    md << "| FE P" << r.order << " | " << g(r.h) << " | " << r.dofs << " | " << g(r.seconds) << " | " << g(r.peak_mb) << " | " << g(worst) << " |\n";
    jruns.push_back({{"order", r.order}, {"element_size_m", r.h}, {"coordinates", r.dofs}, {"seconds", r.seconds},
                     {"peak_rss_mb", r.peak_mb}, {"frequencies_hz", hz}, {"max_relative_error", worst}});
    auto& sr = series[r.order];
    sr.label = "FE P" + std::to_string(r.order) + " (h = " + g(sizes.front()) + " ... " + g(sizes.back()) + " m)";
    sr.x.conservativeResize(sr.x.size() + 1);
    sr.y.conservativeResize(sr.y.size() + 1);
    sr.x(sr.x.size() - 1) = r.seconds;
    sr.y(sr.y.size() - 1) = worst;
  }
  double lumped_worst = 0.0;
  int lumped_unpaired = 0;
  for (int i = 0; i < k_modes; ++i) {
    const double lh = lumped_hz[static_cast<std::size_t>(i)];
    if (std::isnan(lh)) {
      ++lumped_unpaired;
      continue;
    }
    lumped_worst = std::max(lumped_worst, error(lh, i));
    csv << "lumped,-,-," << system.n_dofs() << "," << g(lumped_seconds) << ",-," << i + 1 << "," << g(lh) << ","
        << g(limit[static_cast<std::size_t>(i)].limit) << "," << g(error(lh, i)) << "\n";
  }
  md << "| lumped | - | " << system.n_dofs() << " | " << g(lumped_seconds) << " | - | " << g(lumped_worst)
     << (lumped_unpaired ? " (" + std::to_string(lumped_unpaired) + " modes without a lumped partner)" : std::string()) << " |\n";
  md << "\n![error against run time](convergence.svg)\n";
  j["runs"] = jruns;
  j["lumped"] = {{"coordinates", system.n_dofs()}, {"seconds", lumped_seconds}, {"frequencies_hz", lumped_hz},
                 {"max_relative_error", lumped_worst}, {"modes_without_partner", lumped_unpaired}};
  std::vector<io::Series> plot;
  for (auto& [order, sr] : series) plot.push_back(sr);
  io::Series lp;
  lp.label = "lumped (" + std::to_string(system.n_dofs()) + " coordinates)";
  lp.x = Eigen::VectorXd::Constant(1, lumped_seconds);
  lp.y = Eigen::VectorXd::Constant(1, std::max(lumped_worst, 1e-12));
  plot.push_back(lp);
  io::PlotOptions po;
  po.log_x = po.log_y = po.markers = true;
  const std::string svg = io::line_plot_svg("Max relative frequency error of the first " + std::to_string(k_modes) +
                                                " flexible modes against run time",
                                            "run time (s)", "relative error", plot, po);
  io::write_output(out("convergence.csv"), csv.str(), inputs);
  io::write_output(out("convergence.json"), j.dump(1) + "\n", inputs);
  io::write_output(out("convergence.md"), md.str(), inputs);
  io::write_output(out("convergence.svg"), svg, inputs);
  std::cout << md.str();
  return kExitSuccess;
}

}  // namespace gearvib::app
