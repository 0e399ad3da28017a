// gearvib: vibration of multi-mesh counter-shaft gear transmissions. One program, subcommands.
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "gearvib/lumped/read_scene.hpp"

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "gearvib: error: " << e.what() << "\n"
              << "Run 'gearvib --help' or 'gearvib SUBCOMMAND --help' for usage.\n";
    return gearvib::app::kExitBadInput;
  }

  try {
    if (app.got_subcommand("modes")) return gearvib::app::run_modes(modes_options);
    if (app.got_subcommand("response")) return gearvib::app::run_response(response_options);
    if (app.got_subcommand("sweep")) return gearvib::app::run_sweep(sweep_options);
  } catch (const gearvib::io::InputError& e) {
    std::cerr << "gearvib: error: " << e.what() << "\n";
    return gearvib::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "gearvib: internal error: " << e.what() << "\n";
    return gearvib::app::kExitFailure;
  }
  return gearvib::app::kExitFailure;
}
