#include "fem_commands.hpp"

#include <cstdio>
#include <iostream>

#include "../gearvib/commands.hpp"
#include "gearvib/core/vtk.hpp"
#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/fem/mpi.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/fem/write_fem.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_fem_overrides(CLI::App* cmd, FemOverrides& o, const std::string& modes_help) {
  cmd->add_option("--mesh", o.mesh, "use this mesh (ASCII MSH 4.1 or 2.2) instead of [fem] mesh_file or Gmsh");
  cmd->add_option("--modes", o.modes, modes_help.empty() ? "flexible modes to compute ([fem] modes, default 30)" : modes_help)
      ->check(whole_number_in(1, 2000));
  cmd->add_option("--order", o.order, "element order 1 or 2 ([fem] order, default 2)")->check(one_of({"1", "2"}));
  cmd->add_option("--element-size", o.element_size, "largest element edge, m ([fem] element_size)")
      ->check(number_rule("must be > 0 m", [](double v) { return v > 0.0; }));
  cmd->add_option("--shaft-ends", o.shaft_ends, "generated shafts end at the disc mid-planes or run through ([fem] shaft_ends)")
      ->check(one_of(lumped::names<lumped::ShaftEnds>()));
  cmd->add_option("--coupling", o.coupling, "where each gear body's springs act ([fem] coupling_surface, default split: bearings on a hub node, the mesh at the teeth)")
      ->check(one_of(lumped::names<lumped::CouplingSurface>()));
  cmd->add_option("--geometry", o.geometry, "P2 cells curved on the true surfaces or straight-sided ([fem] geometry, default curved)")
      ->check(one_of(lumped::names<lumped::Geometry>()));
  add_corner_refinement_option(cmd, o.corner_refinement);
}

void add_corner_refinement_option(CLI::App* cmd, double& value) {
  cmd->add_option("--corner-refinement", value,
                  "element size at the shaft-disc corners of a generated mesh, as a fraction of the element size "
                  "([fem] corner_refinement, default 0.5; 1 grades nothing)")
      ->check(number_rule("must lie in (0, 1]", [](double v) { return v > 0.0 && v <= 1.0; }));
}

void add_fem_command(CLI::App& app, FemOptions& o) {
  auto* cmd = app.add_subcommand("fem", "natural frequencies and mode shapes of the 3-D FE model "
                                        "(deal.II), with each gear body's fitted rigid-body motion");
  cmd->add_option("scene", o.scene, "scene file (TOML); [material] alone with --mesh solves free bodies")->required();
  add_fem_overrides(cmd, o.fe);
  cmd->add_option("--shift", o.shift, "Lanczos shift sigma, rad^2/s^2, < 0 (default -(0.2*2*pi*f1)^2, f1 from the lumped model)")
      ->check(number_rule("must be < 0 rad^2/s^2 (the shift lies below the rigid-body modes)", [](double v) { return v < 0.0; }));
  cmd->add_option("--eigensolver", o.eigensolver,
                  "block (block Lanczos, the default on one process), lanczos (Spectra's single-vector Lanczos), both on "
                  "CHOLMOD's factor (MUMPS's under mpirun), or slepc (SLEPc Krylov-Schur on MUMPS, the default under mpirun)")
      ->check(one_of(fem::eigensolver_names()));
  cmd->add_option("--block-size", o.block_size, "right-hand sides per solve of the block Lanczos (default 8)")->check(whole_number_in(1, 64));
  cmd->add_option("--json", o.json, "write frequencies, fitted shapes, health and cost as JSON");
  cmd->add_option("--csv", o.csv, "write the frequency table (mode, frequency, digits, least rigid body) as CSV");
  cmd->add_option("--vtu", o.vtu, "write the mode shapes as VTU (ParaView): vector fields mode_NN; FILE.pvtu: pieces FILE_R.vtu beside "
                                  "it, one per MPI rank, each written by its rank");
  cmd->add_option("--pvd", o.pvd, "write FILE.pvd and FILE_mode_NN.vtu per flexible mode (vector 'displacement'): "
                                  "ParaView's time control steps from mode to mode");
  cmd->add_option("--write-mesh", o.write_mesh, "also write the mesh used (.msh)");
  cmd->add_flag("--shapes", o.shapes, "print every fitted coordinate of each mode");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

int run_fem(const FemOptions& o) {
  const auto progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib fem: " << line << std::endl;
  };
  lumped::Scene scene = load_scene(o.scene, io::SceneContent::transmission_or_material);
  apply_fem_overrides(o.fe, scene);
  std::vector<std::string> inputs{o.scene};
  if (scene.fem.mesh_file) inputs.push_back(*scene.fem.mesh_file);
  for (const auto* out : {&o.json, &o.csv, &o.write_mesh})
    if (!out->empty()) io::check_output_path(*out, inputs);
  if (!o.vtu.empty()) io::check_vtu_path(o.vtu, inputs, fem::mpi_ranks());
  if (!o.pvd.empty()) io::check_mode_series_path(o.pvd, inputs);

  if (!o.write_mesh.empty()) {
    if (scene.fem.mesh_file || scene.material_only)
      throw io::InputError("--write-mesh " + o.write_mesh + ": only a generated mesh can be written");
    const fem::Layout layout = fem::make_layout(scene, o.scene);
    fem::write_mesh(layout, fem::scene_mesh_options(scene, layout), o.write_mesh);
    say_wrote("fem", o.write_mesh, o.quiet);
  }
  fem::SolveOptions so;
  so.modes = scene.fem.modes;
  so.shift = o.shift;
  if (!o.eigensolver.empty()) so.eigensolver = fem::eigensolver_from_name(o.eigensolver);
  if (o.block_size > 0) so.block_size = o.block_size;
  so.progress = progress;
  so.keep_fields = !o.vtu.empty() || !o.pvd.empty();  // the mode fields on the mesh only for the files that draw them
  // a .pvtu alone: under mpirun each rank keeps and writes its piece, and no rank gathers the modes
  so.field_pieces = io::is_pvtu_path(o.vtu) && o.pvd.empty();
  const fem::SceneSolution run = fem::solve_scene(
      scene, o.scene, so, [&](const std::string& w) { std::cerr << "gearvib: warning: " << o.scene << ": " << w << "\n"; });
  const fem::Solution& solution = run.solution;
  const std::string& mesh_name = run.mesh_name;
  if (solution.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": the FE modal solve failed: " << solution.message << "\n";
    return kExitFailure;
  }
  if (solution.status == gearvib::Status::inaccurate)
    std::cerr << "gearvib: warning: " << o.scene << ": " << solution.message << "\n";

  io::FemReport report{scene.title, o.scene, mesh_name, &solution};
  if (!o.json.empty()) io::write_output(o.json, io::fem_json(report), inputs);
  say_wrote("fem", o.json, o.quiet);
  if (!o.csv.empty()) io::write_output(o.csv, io::fem_csv(report), inputs);
  say_wrote("fem", o.csv, o.quiet);
  if (!o.vtu.empty()) io::write_vtu(solution, o.vtu, inputs);
  say_wrote("fem", o.vtu, o.quiet);
  if (!o.pvd.empty()) {
    io::write_vtu_series(solution, o.pvd, inputs);
    say_wrote("fem", o.pvd + " (and " + std::to_string(solution.frequencies_hz.size() - solution.n_rigid) + " .vtu files beside it)",
              o.quiet);
  }
  if (!o.quiet) {
    std::vector<double> radius;
    if (!scene.material_only)
      for (const auto& b : lumped::make_gear_train(scene).bodies) radius.push_back(b.pitch_radius);
    std::cout << io::fem_table(report, radius, o.shapes);
  }
  return kExitSuccess;
}

void add_mesh_command(CLI::App& app, MeshCommandOptions& o) {
  auto* cmd = app.add_subcommand("mesh", "mesh a scene's gear bodies and counter-shafts with Gmsh "
                                         "(physical volumes pinion_1, gear_1, countershaft_1, ...)");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("-o,--output", o.output, "mesh file: .msh (ASCII MSH 4.1) or .inp (Abaqus/CalculiX)")->required();
  cmd->add_option("--order", o.order, "element order: 1 (tet4) or 2 (tet10, mid-edge nodes on the curved surfaces)")
      ->check(one_of({"1", "2"}));
  cmd->add_flag("--straight", o.straight, "with --order 2: mid-edge nodes at the edges' midpoints (straight-sided tet10)");
  cmd->add_option("--element-size", o.element_size, "largest element edge, m ([fem] element_size)")
      ->check(number_rule("must be > 0 m", [](double v) { return v > 0.0; }));
  cmd->add_option("--curvature-elements", o.curvature_elements,
                  "elements per full circle on curved faces ([fem] curvature_elements)")
      ->check(whole_number_in(6, 360));
  add_corner_refinement_option(cmd, o.corner_refinement);
  cmd->add_flag("-v,--verbose", o.verbose, "show Gmsh's log");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

int run_mesh(const MeshCommandOptions& o) {
  const lumped::Scene scene = load_scene(o.scene);
  io::check_output_path(o.output, {o.scene});
  const fem::Layout layout = fem::make_layout(scene, o.scene);
  fem::MeshOptions mo = fem::scene_mesh_options(scene, layout);
  if (o.element_size > 0) mo.element_size = o.element_size;
  if (o.curvature_elements > 0) mo.curvature_elements = o.curvature_elements;
  if (o.corner_refinement > 0) mo.corner_refinement = o.corner_refinement;
  mo.order = o.order;
  mo.straight_edges = o.straight;
  mo.verbose = o.verbose;
  fem::check_mesh_fits(layout, mo.element_size, /*order=*/0, o.scene);
  const fem::MeshData mesh = fem::write_mesh(layout, mo, o.output);
  const fem::MeshStatistics statistics = fem::mesh_statistics(mesh);
  if (!o.quiet) {
    std::cout << "gearvib mesh: wrote " << o.output << " (element size " << mo.element_size << " m, order "
              << mo.order << (mo.order == 2 ? (mo.straight_edges ? ", straight" : ", curved") : "") << "): " << statistics.all.cells << " tetrahedra\n"
              << fem::mesh_statistics_table(statistics)
              << "  quality: mean ratio 12 (3V)^(2/3) / sum of squared edges, 1 for a regular tetrahedron\n";
    if (mo.order == 1 && fem::curved_geometry(scene))
      std::cout << "  note: 4-node tetrahedra: 'gearvib fem --mesh " << o.output
                << "' solves P2 on straight-sided cells, not on the curved cells of the mesh gearvib fem makes itself; "
                   "--order 2 writes those\n";
  }
  if (o.element_size > 0 || scene.fem.element_size)
    if (const std::string w = fem::size_saturation_warning(mo.element_size, statistics); !w.empty())
      std::cerr << "gearvib: warning: " << o.scene << ": " << w << "\n";
  return kExitSuccess;
}

}  // namespace gearvib::app
