#pragma once
// gearvib compare: the lumped model against the FE model of the same scene, mode by mode, with
// a verdict (exit 0 pass, 1 fail, 2 bad input) and an optional report folder.
#include <string>

#include <CLI/CLI.hpp>

#include "fem_commands.hpp"

namespace gearvib::app {

struct CompareOptions {
  std::string scene, report, json;
  double mac_floor = 0.9, tolerance = 0.03, band_max = 0.0;
  FemOverrides fe;
  bool quiet = false;
};
void add_compare_command(CLI::App& app, CompareOptions& options);
int run_compare(const CompareOptions& options);

}  // namespace gearvib::app
