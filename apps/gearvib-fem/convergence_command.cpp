#include "convergence_command.hpp"

#include <iostream>

#include "../gearvib/commands.hpp"
#include "fem_commands.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/convergence.hpp"
#include "gearvib/studies/convergence_report.hpp"

namespace gearvib::app {

void add_convergence_command(CLI::App& app, ConvergenceOptions& o) {
  auto* cmd = app.add_subcommand("convergence", "FE frequencies on a ladder of mesh sizes and orders against their "
                                                "Richardson limit, with the lumped model: error against run time");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--sizes", o.sizes, "element sizes, m (default: the three coarsest of 2, 1.41, 1, 0.71, 0.5 x the scene's whose meshes differ by >= 15 %)")
      ->delimiter(',')->check(number_rule("must be > 0 m", [](double v) { return v > 0.0; }));
  cmd->add_option("--orders", o.orders, "element orders (default 1,2)")->delimiter(',')->check(one_of({"1", "2"}));
  cmd->add_option("--modes", o.modes, "first flexible modes to measure (default 6)")->check(whole_number_in(1, 200));
  cmd->add_option("--out", o.out, "folder for convergence.csv, .json, .md and .svg (default convergence)");
  cmd->add_option("--geometry", o.geometry, "P2 cells curved on the true surfaces or straight-sided ([fem] geometry, default curved)")
      ->check(one_of(lumped::names<lumped::Geometry>()));
  add_corner_refinement_option(cmd, o.corner_refinement);
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

int run_convergence(const ConvergenceOptions& o) {
  lumped::Scene scene = load_scene(o.scene);
  if (const auto geometry = lumped::from_string<lumped::Geometry>(o.geometry)) scene.fem.geometry = *geometry;
  if (o.corner_refinement > 0) scene.fem.corner_refinement = o.corner_refinement;
  const std::vector<std::string> inputs{o.scene};
  studies::ConvergenceOptions co;
  co.sizes = o.sizes;
  co.orders = o.orders;
  co.modes = o.modes;
  co.progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib convergence: " << line << std::endl;
  };
  co.warning = [](const std::string& line) { std::cerr << "gearvib convergence: warning: " << line << "\n"; };
  co.validate();
  studies::check_convergence_scene(scene, o.scene);
  io::prepare_output_folder(o.out, studies::convergence_report_files(), inputs);
  const studies::Convergence c = studies::scene_convergence(scene, o.scene, co);
  if (c.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": " << c.message << "\n";
    return kExitFailure;
  }
  studies::write_convergence_report(c, o.out, inputs);
  for (const auto& w : c.warnings) std::cerr << "gearvib convergence: warning: " << w << "\n";
  say_wrote("convergence", o.out + "/convergence.md", o.quiet);
  if (!o.quiet) std::cout << studies::convergence_markdown(c);
  return kExitSuccess;
}

}  // namespace gearvib::app
