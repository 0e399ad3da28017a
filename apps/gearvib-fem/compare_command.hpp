#pragma once
// gearvib compare: the lumped model against the FE model of the same scene, mode by mode, with
// a verdict (exit 0 pass, 1 fail, 2 bad input) and an optional report folder.
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "fem_commands.hpp"
#include "gearvib/studies/comparison.hpp"

namespace gearvib::app {

/// The flags compare and update share: the verdict's criteria, the band and the FE overrides.
struct CorrelationFlags {
  double mac_floor = 0.9, tolerance = 0.03;
  std::string band;  ///< "FROM:TO" or "TO", Hz ("": every lumped flexible mode)
  FemOverrides fe;
};
/// Registers --mac-floor, --tolerance, --band (whose modes are `band_use`: "judge", "fit and
/// judge") and the FE overrides on `cmd`.
void add_correlation_flags(CLI::App* cmd, CorrelationFlags& flags, const std::string& band_use);
/// The library's options from the flags, validated: an error names its flag and `scene`.
studies::ComparisonOptions comparison_options(const CorrelationFlags& flags, const std::string& scene);

struct CompareOptions {
  std::string scene, report, json;
  CorrelationFlags criteria;
  bool quiet = false;
};
void add_compare_command(CLI::App& app, CompareOptions& options);
int run_compare(const CompareOptions& options);

}  // namespace gearvib::app
