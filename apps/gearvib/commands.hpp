#pragma once
// The subcommands of the gearvib program: options, registration with CLI11, and the runner.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace gearvib::app {

constexpr int kExitSuccess = 0;
constexpr int kExitFailure = 1;   ///< the computation failed (a numerical status), or a bug
constexpr int kExitBadInput = 2;  ///< the user's input (scene, flags) is wrong

/// Options of `gearvib modes`.
struct ModesOptions {
  std::string scene;
  std::string json, csv;
  std::string shaft_model;  ///< "", "timoshenko" or "rigid"
  bool raw_entries = false;
  bool quiet = false;
};

void add_modes_command(CLI::App& app, ModesOptions& options);
int run_modes(const ModesOptions& options);

}  // namespace gearvib::app
