#include "gearvib/studies/comparison.hpp"

#include <chrono>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/studies/mode_sets.hpp"

namespace gearvib::studies {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void ComparisonOptions::validate() const {
  const auto& c = correlation;
  io::require(c.mac_floor >= 0.0 && c.mac_floor <= 1.0, "CorrelationOptions", "mac_floor", io::format_number(c.mac_floor),
              "must lie in [0, 1]");
  io::require(c.tolerance >= 0.0, "CorrelationOptions", "tolerance", io::format_number(c.tolerance), "must be >= 0");
  io::require(c.cluster_gap >= 0.0 && c.cluster_gap < 1.0, "CorrelationOptions", "cluster_gap",
              io::format_number(c.cluster_gap), "must lie in [0, 1)");
  io::require(c.band_max_hz >= 0.0, "CorrelationOptions", "band_max_hz", io::format_number(c.band_max_hz),
              "must be >= 0 Hz (0: what the FE modes cover)");
  lumped.validate();
  fe.validate();
  diagnosis.validate();
}

Comparison compare_models(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& o) {
  o.validate();
  const auto progress = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  Comparison run;
  run.scene_path = scene_path;
  run.scene = scene;
  run.options = o.correlation;
  run.lumped_options = o.lumped;
  // ---- the lumped model
  auto t0 = std::chrono::steady_clock::now();
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  run.system = lumped::assemble(train);
  run.lumped = lumped::solve_modes(run.system, o.lumped);
  run.lumped_seconds = seconds_since(t0);
  if (run.lumped.status == Status::failed) return run;
  progress("lumped model: " + std::to_string(run.system.n_dofs()) + " coordinates, " +
           std::to_string(run.lumped.n_modes()) + " modes");

  // ---- the FE model
  t0 = std::chrono::steady_clock::now();
  progress(scene.fem.mesh_file ? "reading " + *scene.fem.mesh_file : "meshing the scene with Gmsh");
  fem::MeshData mesh = fem::scene_mesh(scene, scene_path);
  const double mesh_seconds = seconds_since(t0);
  run.mesh_name = fem::mesh_description(scene, scene_path);
  const fem::Problem problem = fem::make_problem(scene, std::move(mesh), scene_path);
  fem::SolveOptions so = o.fe;
  so.modes = scene.fem.modes;
  so.progress = [&](const std::string& line) { progress("fem: " + line); };
  run.fe = fem::solve(problem, so);
  run.fe.costs.insert(run.fe.costs.begin(), fem::StageCost{"mesh", mesh_seconds, 0.0});
  run.fe_seconds = seconds_since(t0);
  if (run.fe.status == Status::failed) return run;

  // ---- common coordinates: the FE model's (the lumped full coordinates without inner shaft nodes)
  const compare::ModeSet lumped_set = lumped_mode_set(run.system, run.lumped, run.fe.coordinates);
  const compare::ModeSet fe_set = fe_mode_set(run.fe);
  run.weight = lumped::assemble_springs(train).mass.asDiagonal();
  run.correlation = compare::correlate(lumped_set, fe_set, run.weight, o.correlation);
  for (auto& pair : run.correlation.pairs) {
    if (pair.pass) continue;
    int j = pair.fe;
    if (j < 0) run.correlation.weighted_mac.row(pair.lumped).maxCoeff(&j);
    pair.reason += "; " + where_shapes_differ(lumped_set.shapes.col(lumped_set.n_rigid + pair.lumped),
                                              fe_set.shapes.col(fe_set.n_rigid + j), run.weight, run.fe.coordinates) +
                   "; FE mode " + std::to_string(j + 1 + run.fe.n_rigid) + ": " +
                   explain_fe_mode(run.fe, run.fe.n_rigid + j, o.diagnosis);
  }
  for (int j : run.correlation.unpaired_fe)
    run.unpaired_why.push_back(explain_fe_mode(run.fe, run.fe.n_rigid + j, o.diagnosis));
  return run;
}

}  // namespace gearvib::studies
