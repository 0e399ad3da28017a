#include "compare_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../gearvib/commands.hpp"
#include "compare_report.hpp"
#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_compare_command(CLI::App& app, CompareOptions& o) {
  auto* cmd = app.add_subcommand("compare", "correlate the lumped model with the FE model of the same scene: "
                                            "MAC pairing, +/-3 % verdict (exit 0 pass, 1 fail), report");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--report", o.report, "write report.html, report.md, JSON, CSV and SVG into this folder");
  cmd->add_option("--json", o.json, "write the correlation as JSON");
  cmd->add_option("--mac-floor", o.mac_floor, "weighted MAC a pair needs (default 0.9)")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--tolerance", o.tolerance, "relative frequency tolerance (default 0.03, the paper's)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--band", o.band_max, "compare lumped modes up to this frequency, Hz (default: what the FE modes cover)")
      ->check(CLI::PositiveNumber);
  add_fem_overrides(cmd, o.fe);
  cmd->add_flag("-q,--quiet", o.quiet, "no progress and no table, only the verdict line");
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string percent(double x, int digits = 0) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f %%", digits, 100.0 * x);
  return b;
}

}  // namespace

std::string explain_fe_mode(const fem::Solution& fe, int mode) {
  // The body holding most of the kinetic energy, and whether it moves rigidly.
  int top = 0;
  fe.group_energy.col(mode).maxCoeff(&top);
  const std::string& name = fe.group_names[static_cast<std::size_t>(top)];
  const double share = fe.group_energy(top, mode);
  // The least rigid gear body among those that carry a fair share of the energy.
  int soft = -1;
  double rigidity = 1.0;
  for (int r = 0; r < fe.body_rigidity.rows(); ++r) {
    const int g = fe.reference_group[static_cast<std::size_t>(r)];
    if (fe.group_energy(g, mode) < 0.15) continue;
    if (fe.body_rigidity(r, mode) < rigidity) rigidity = fe.body_rigidity(r, mode), soft = g;
  }
  if (soft >= 0 && rigidity < 0.9)
    return fe.group_names[static_cast<std::size_t>(soft)] + " deforms: only " + percent(rigidity) +
           " of its kinetic energy is rigid-body motion (a hub, web or disc mode the rigid gear body cannot have)";
  if (name.rfind("countershaft", 0) == 0 && share > 0.3)
    return name + " holds " + percent(share) + " of the kinetic energy: shaft bending and inertia that the two-node lumping does not represent";
  return name + " holds " + percent(share) + " of the kinetic energy and moves nearly rigidly: the FE shaft, hub or bearing-seat stiffness differs from the lumped springs";
}

/// Where two shapes on the common coordinates differ most: the body (6 coordinates) or rotor
/// holding the largest share of the w-weighted difference of the w-normalised, sign-aligned
/// shapes, and whether its translations or rotations carry it.
std::string where_shapes_differ(const Eigen::VectorXd& lumped, const Eigen::VectorXd& fe, const Eigen::MatrixXd& w,
                                const std::vector<lumped::Coordinate>& labels) {
  Eigen::VectorXd a = lumped / std::sqrt(lumped.dot(w * lumped));
  Eigen::VectorXd b = fe / std::sqrt(std::max(fe.dot(w * fe), 1e-300));
  if (a.dot(w * b) < 0.0) b = -b;
  const Eigen::VectorXd d = a - b;
  std::map<std::string, std::pair<double, double>> share;  // body → (translations, rotations)
  double total = 0.0;
  for (int r = 0; r < d.size(); ++r) {
    const std::string& label = labels[static_cast<std::size_t>(r)].label;
    const auto dot = label.find('.');
    const double e = w(r, r) * d(r) * d(r);
    total += e;
    auto& s = share[label.substr(0, dot)];
    (label.find(".theta_") != std::string::npos ? s.second : s.first) += e;
  }
  std::string best;
  double best_share = -1.0;
  bool rotations = false;
  for (const auto& [body, e] : share)
    if (e.first + e.second > best_share) best = body, best_share = e.first + e.second, rotations = e.second > e.first;
  return "the shapes differ most at " + best + " (" + percent(total > 0 ? best_share / total : 0.0) + " of the difference, in its " +
         (rotations ? "rotations" : "translations") + ")";
}

compare::ModeSet lumped_mode_set(const lumped::System& system, const lumped::ModalResult& modes,
                                 const std::vector<lumped::Coordinate>& coordinates) {
  const Eigen::MatrixXd full = lumped::expand(system, modes.shapes);
  std::map<std::string, int> row_of;
  for (int r = 0; r < system.n_full_dofs(); ++r) row_of[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
  compare::ModeSet set;
  set.frequencies_hz = modes.frequencies_hz;
  set.n_rigid = modes.n_rigid;
  set.shapes.resize(static_cast<Eigen::Index>(coordinates.size()), full.cols());
  for (std::size_t r = 0; r < coordinates.size(); ++r)
    set.shapes.row(static_cast<Eigen::Index>(r)) = full.row(row_of.at(coordinates[r].label));
  return set;
}

int run_compare(const CompareOptions& o) {
  const auto progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib compare: " << line << std::endl;
  };
  lumped::Scene scene = io::read_scene(o.scene);
  apply_fem_overrides(o.fe, scene);
  std::vector<std::string> inputs{o.scene};
  if (scene.fem.mesh_file) inputs.push_back(*scene.fem.mesh_file);
  if (!o.json.empty()) io::check_output_path(o.json, inputs);
  if (!o.report.empty()) prepare_report_folder(o.report, inputs);

  CompareRun run;
  run.scene_path = o.scene;
  run.scene = scene;
  // ---- the lumped model
  auto t0 = std::chrono::steady_clock::now();
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  run.system = lumped::assemble(train);
  run.lumped = lumped::solve_modes(run.system);
  run.lumped_seconds = seconds_since(t0);
  if (!report_modal_status(run.lumped, o.scene)) return kExitFailure;
  progress("lumped model: " + std::to_string(run.system.n_dofs()) + " coordinates, " +
           std::to_string(run.lumped.n_modes()) + " modes");

  // ---- the FE model
  t0 = std::chrono::steady_clock::now();
  progress(scene.fem.mesh_file ? "reading " + *scene.fem.mesh_file : "meshing the scene with Gmsh");
  fem::MeshData mesh = fem::scene_mesh(scene, o.scene);
  const double mesh_seconds = seconds_since(t0);
  run.mesh_name = mesh_description(scene, o.scene);
  const fem::Problem problem = fem::make_problem(scene, std::move(mesh), o.scene);
  fem::SolveOptions so;
  so.modes = scene.fem.modes;
  so.progress = [&](const std::string& line) { progress("fem: " + line); };
  run.fe = fem::solve(problem, so);
  run.fe.costs.insert(run.fe.costs.begin(), fem::StageCost{"mesh", mesh_seconds, 0.0});
  run.fe_seconds = seconds_since(t0);
  if (run.fe.status == fem::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": the FE modal solve failed: " << run.fe.message << "\n";
    return kExitFailure;
  }

  // ---- common coordinates: the FE model's (the lumped full coordinates without inner shaft nodes)
  const compare::ModeSet lumped_set = lumped_mode_set(run.system, run.lumped, run.fe.coordinates);
  compare::ModeSet fe_set;
  fe_set.frequencies_hz = run.fe.frequencies_hz;
  fe_set.shapes = run.fe.fitted;
  fe_set.n_rigid = run.fe.n_rigid;
  run.weight = lumped::assemble_springs(train).mass.asDiagonal();
  compare::CorrelationOptions co;
  co.mac_floor = o.mac_floor;
  co.tolerance = o.tolerance;
  co.band_max_hz = o.band_max;
  run.options = co;
  run.correlation = compare::correlate(lumped_set, fe_set, run.weight, co);
  for (auto& pair : run.correlation.pairs) {
    if (pair.pass) continue;
    int j = pair.fe;
    if (j < 0) run.correlation.weighted_mac.row(pair.lumped).maxCoeff(&j);
    pair.reason += "; " + where_shapes_differ(lumped_set.shapes.col(lumped_set.n_rigid + pair.lumped),
                                              fe_set.shapes.col(fe_set.n_rigid + j), run.weight, run.fe.coordinates) +
                   "; FE mode " + std::to_string(j + 1 + run.fe.n_rigid) + ": " + explain_fe_mode(run.fe, run.fe.n_rigid + j);
  }
  for (int j : run.correlation.unpaired_fe) run.unpaired_why.push_back(explain_fe_mode(run.fe, run.fe.n_rigid + j));

  if (!o.json.empty()) io::write_output(o.json, correlation_json(run), inputs);
  if (!o.report.empty()) {
    write_report(run, o.report);
    progress("report: " + o.report + "/report.html");
  }
  if (!o.quiet) std::cout << correlation_table(run);
  std::cout << (run.correlation.pass ? "PASS: " : "FAIL: ") << run.correlation.summary << "\n";
  return run.correlation.pass ? kExitSuccess : kExitFailure;
}

}  // namespace gearvib::app
