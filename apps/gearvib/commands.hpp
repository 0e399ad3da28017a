#pragma once
// The subcommands of the gearvib program: options, registration with CLI11, and the runner.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gearvib/core/error.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene_path.hpp"

namespace gearvib::app {

constexpr int kExitSuccess = 0;
constexpr int kExitFailure = 1;   ///< the computation failed (a numerical status), or a bug
constexpr int kExitBadInput = 2;  ///< the user's input (scene, flags) is wrong

/// Reports a failed (error) or inaccurate (warning) modal solve of `where` on stderr; false
/// when the solve failed and the command must stop with kExitFailure.
bool report_modal_status(const lumped::ModalResult& modes, const std::string& where);

/// Runs `command` and maps its exceptions to the exit status: bad input (io::InputError) is
/// one line `gearvib: error: …` and kExitBadInput, anything else an internal error and
/// kExitFailure.
int run_reporting_errors(const std::function<int()>& command);

/// `PATH=TEXT` of the flag `option` split into the scene key at PATH (checked against `scene`)
/// and TEXT; io::InputError naming the flag otherwise.
std::pair<lumped::SceneKey, std::string> scene_key_and_value(const lumped::Scene& scene, const std::string& option,
                                                             const std::string& text);
/// `text` as a number (all of it); io::InputError naming `option` otherwise.
double number_of(const std::string& option, const std::string& text);

using io::with_flag;

/// A CLI11 check: a whole number >= 1, else "N: must be >= 1 (`meaning`)".
CLI::Validator count_at_least_one(const std::string& meaning);
/// A CLI11 check: a finite number for which `ok` holds, else "X: `rule`" (e.g. "must be > 0 m").
CLI::Validator number_rule(const std::string& rule, const std::function<bool(double)>& ok);

/// Parses the command line; when parsing ends the run (--help, --version, a parse error: one
/// line and `usage_hint`, kExitBadInput) returns the exit status, else nothing.
std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& usage_hint);

/// Options of `gearvib modes`.
struct ModesOptions {
  std::string scene;
  std::string json, csv;
  std::string plot;         ///< prefix of the mode-shape pictures ("" none)
  std::string shaft_model;  ///< "", "timoshenko" or "rigid"
  bool raw_entries = false;
  bool quiet = false;
};

void add_modes_command(CLI::App& app, ModesOptions& options);
int run_modes(const ModesOptions& options);

/// Options of `gearvib response`.
struct ResponseCommandOptions {
  std::string scene;
  double from = 10.0, to = 0.0, step = 0.0;  ///< to 0: past every mode with mesh strain energy, at least 5000 Hz
  int points = 1000;
  std::string axis = "mesh", method = "modal";
  int modes = -1;
  std::vector<std::string> outputs;
  int excite = 0;  ///< 1-based mesh, 0 = all
  std::vector<int> harmonics;
  bool unit_error = false;
  double damping = -1.0;
  std::string csv, svg;
  std::vector<std::string> sets;  ///< PATH=VALUE applied to the scene
  std::string family;             ///< PATH=FROM:TO:STEP, one curve per value
  bool quiet = false;
};

void add_response_command(CLI::App& app, ResponseCommandOptions& options);
int run_response(const ResponseCommandOptions& options);

/// Options of `gearvib campbell`.
struct CampbellOptions {
  std::string scene;
  double from_rpm = 0.0, to_rpm = 0.0;  ///< to 0: the default
  double min_share = 0.05;              ///< crossings listed and marked from this mesh strain-energy share
  std::vector<int> harmonics;
  std::string csv, svg, shaft_model;
  bool quiet = false;
};

void add_campbell_command(CLI::App& app, CampbellOptions& options);
int run_campbell(const CampbellOptions& options);

/// Options of `gearvib sweep`.
struct SweepCommandOptions {
  std::string scene;
  std::vector<std::string> sets, measures;
  std::string band = "1000:3000";
  double band_step = 2.0;
  std::string axis = "excitation";
  int excite = 0;
  std::vector<int> harmonics;
  bool unit_error = false;
  double damping = -1.0;
  int frequencies = 0, threads = 0;
  std::string csv, json, plot;
  bool quiet = false, timing = false, dense_modes = false;
};

void add_sweep_command(CLI::App& app, SweepCommandOptions& options);
int run_sweep(const SweepCommandOptions& options);

}  // namespace gearvib::app
