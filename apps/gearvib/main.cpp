// gearvib: vibration of multi-mesh counter-shaft gear transmissions. One program, subcommands.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace {

/// Runs `gearvib-fem SUBCOMMAND ARGS…` from gearvib's own folder in place of this process: the FE
/// commands link deal.II and Gmsh, which the lumped commands must not load.
int run_fe_program(const std::string& subcommand, const std::vector<std::string>& args) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto program = (ec ? std::filesystem::path(".") : self.parent_path()) / "gearvib-fem";
  if (!std::filesystem::exists(program, ec)) {
    std::cerr << "gearvib: error: 'gearvib " << subcommand << "' needs the FE model, which this "
              << "build does not have (" << program.string() << " is missing): run "
              << "scripts/install-deps.sh and rebuild\n";
    return gearvib::app::kExitFailure;
  }
  std::vector<std::string> words{program.string(), subcommand};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  // One BLAS thread unless the user says otherwise: CHOLMOD's many small supernodal kernels
  // ran faster so on this 2-core machine (n = 2 scene, 158k coordinates: factorization 5.3 ->
  // 4.6 s, Lanczos 10.2 -> 8.5 s; docs/benchmarks.md). OpenBLAS reads it when it loads.
  setenv("OPENBLAS_NUM_THREADS", "1", /*overwrite=*/0);
  // Transparent huge pages for glibc's heap: page faults on the large fresh allocations of
  // assembly (matrices, patterns) cost the n = 2 run at 170k coordinates 2 s of its 22 s on this
  // virtual machine (docs/benchmarks.md). glibc reads its tunables when the program starts.
  setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", /*overwrite=*/0);
  std::cout.flush();
  execv(program.c_str(), argv.data());
  std::cerr << "gearvib: error: cannot run " << program.string() << ": " << std::strerror(errno) << "\n";
  return gearvib::app::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gearvib: natural frequencies and mode shapes of n-mesh "
               "counter-shaft gear transmissions (Lim & Li lumped model)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gearvib 0.1.0");

  gearvib::app::ModesOptions modes_options;
  gearvib::app::add_modes_command(app, modes_options);
  gearvib::app::ResponseCommandOptions response_options;
  gearvib::app::add_response_command(app, response_options);
  gearvib::app::SweepCommandOptions sweep_options;
  gearvib::app::add_sweep_command(app, sweep_options);
  gearvib::app::CampbellOptions campbell_options;
  gearvib::app::add_campbell_command(app, campbell_options);
  gearvib::app::InitOptions init_options;
  gearvib::app::add_init_command(app, init_options);

  // The FE commands, run by gearvib-fem (their options and --help are its own).
  const std::vector<std::pair<const char*, const char*>> fe_commands = {
      {"fem", "natural frequencies and mode shapes of the 3-D FE model (deal.II); see 'gearvib fem --help'"},
      {"mesh", "mesh a scene's bodies with Gmsh (.msh or .inp); see 'gearvib mesh --help'"},
      {"compare", "lumped against FE model, MAC pairing and +/-3 % verdict, report; see 'gearvib compare --help'"},
      {"convergence", "FE error against run time on a ladder of meshes and orders, with the lumped model"},
      {"update", "fit the lumped model's stiffnesses to the FE modes, write the updated scene; see 'gearvib update --help'"}};
  for (const auto& [name, description] : fe_commands) {
    auto* sub = app.add_subcommand(name, description);
    sub->prefix_command();
    sub->set_help_flag();
    sub->allow_extras();
  }

  if (const auto status = gearvib::app::parse_or_exit(app, argc, argv))
    return *status;

  for (const auto& [name, description] : fe_commands)
    if (app.got_subcommand(name)) return run_fe_program(name, app.get_subcommand(name)->remaining());

  return gearvib::app::run_reporting_errors([&] {
    if (app.got_subcommand("modes")) return gearvib::app::run_modes(modes_options);
    if (app.got_subcommand("response")) return gearvib::app::run_response(response_options);
    if (app.got_subcommand("sweep")) return gearvib::app::run_sweep(sweep_options);
    if (app.got_subcommand("campbell")) return gearvib::app::run_campbell(campbell_options);
    if (app.got_subcommand("init")) return gearvib::app::run_init(init_options);
    return gearvib::app::kExitFailure;
  });
}
