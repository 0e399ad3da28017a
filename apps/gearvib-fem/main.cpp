// gearvib-fem: the FE subcommands of gearvib (fem, mesh, compare, convergence, update). `gearvib fem …` runs this program, so
// that the lumped commands never load deal.II or Gmsh.
#include <iostream>

#include <CLI/CLI.hpp>

#include "../gearvib/commands.hpp"
#include "compare_command.hpp"
#include "convergence_command.hpp"
#include "fem_commands.hpp"
#include "update_command.hpp"
#include "gearvib/fem/mpi.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"gearvib-fem: the 3-D FE model of gearvib (run it as 'gearvib fem' or 'gearvib mesh')"};
  app.name("gearvib");
  app.require_subcommand(1);
  gearvib::app::FemOptions fem_options;
  gearvib::app::add_fem_command(app, fem_options);
  gearvib::app::MeshCommandOptions mesh_options;
  gearvib::app::add_mesh_command(app, mesh_options);
  gearvib::app::CompareOptions compare_options;
  gearvib::app::add_compare_command(app, compare_options);
  gearvib::app::ConvergenceOptions convergence_options;
  gearvib::app::add_convergence_command(app, convergence_options);
  gearvib::app::UpdateCommandOptions update_options;
  gearvib::app::add_update_command(app, update_options);
  if (const auto status = gearvib::app::parse_or_exit(app, argc, argv))
    return *status;
  return gearvib::app::run_reporting_errors([&] {
    if (app.got_subcommand("fem")) return gearvib::app::run_fem(fem_options);
    if (app.got_subcommand("mesh")) return gearvib::app::run_mesh(mesh_options);
    if (app.got_subcommand("compare")) return gearvib::app::run_compare(compare_options);
    if (app.got_subcommand("convergence")) return gearvib::app::run_convergence(convergence_options);
    if (app.got_subcommand("update")) return gearvib::app::run_update(update_options);
    return gearvib::app::kExitFailure;
  });
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun the ranks other than 0 serve rank 0's distributed solves and exit with its status.
  if (gearvib::fem::start_mpi_if_launched() != 0) return gearvib::fem::serve_mpi_workers();
  const int status = run(argc, argv);
  gearvib::fem::stop_mpi_workers(status);
  return status;
}
