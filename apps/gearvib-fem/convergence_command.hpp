#pragma once
// gearvib convergence: the FE model on a ladder of mesh sizes and element orders, each with its
// run time, memory and frequencies, their errors against the Richardson-extrapolated limit, and
// the lumped model's error and run time on the same plot.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace gearvib::app {

struct ConvergenceOptions {
  std::string scene, out = "convergence";
  std::vector<double> sizes;        ///< m, empty: 2, 1.41 and 1 times the scene's element size
  std::vector<int> orders{1, 2};
  int modes = 6;                    ///< first flexible modes whose error is measured
  std::string geometry;             ///< overrides [fem] geometry when given
  double corner_refinement = 0.0;   ///< overrides [fem] corner_refinement when > 0
  bool quiet = false;
};
void add_convergence_command(CLI::App& app, ConvergenceOptions& options);
int run_convergence(const ConvergenceOptions& options);

}  // namespace gearvib::app
