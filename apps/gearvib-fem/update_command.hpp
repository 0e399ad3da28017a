#pragma once
// gearvib update: the lumped model's stiffnesses fitted to the FE modes of the same scene, written
// as an updated scene (exit 0 when the updated model passes, 1 when not, 2 bad input).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "compare_command.hpp"

namespace gearvib::app {

struct UpdateCommandOptions {
  std::string scene, out, from;
  std::vector<std::string> parameters, weights;
  CorrelationFlags criteria;
  double pair_floor = 0.8, regularisation = 0.01, deadband = 0.01, min_factor = 0.01, max_factor = 100.0;
  bool quiet = false;
};
void add_update_command(CLI::App& app, UpdateCommandOptions& options);
int run_update(const UpdateCommandOptions& options);

}  // namespace gearvib::app
