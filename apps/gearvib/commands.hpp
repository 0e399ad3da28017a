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
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/scene_path.hpp"

namespace gearvib::app {

constexpr int kExitSuccess = 0;
constexpr int kExitFailure = 1;   ///< the computation failed (a numerical status), or a bug
constexpr int kExitBadInput = 2;  ///< the user's input (scene, flags) is wrong

/// Reports a failed (error) or inaccurate (warning) modal solve of `where` on stderr; false
/// when the solve failed and the command must stop with kExitFailure.
bool report_modal_status(const lumped::ModalResult& modes, const std::string& where);

/// Runs `command` and maps its exceptions to the exit status: bad input (io::InputError) is
/// one line `gearvib: error: …` per line of its message, and kExitBadInput, anything else an internal error and
/// kExitFailure.
int run_reporting_errors(const std::function<int()>& command);

/// The error `e` of an options struct or a library request as the flag that set it: "--flag:
/// value: rule (context)" when `flag_of` maps its key path to a flag (or the key path is a flag
/// already), else "context: message". The one style of every flag error.
io::InputError flag_error(const io::InputError& e, const std::map<std::string, std::string>& flag_of,
                          const std::string& context);

/// Applies every `PATH=VALUE` of `sets` (`--set`, repeatable) to `scene`, in order, and checks the
/// scene's rules after; io::InputError "--set: PATH=VALUE: rule" or "--set: key = value: rule".
void apply_sets(lumped::Scene& scene, const std::vector<std::string>& sets);

/// "gearvib COMMAND: wrote PATH" on stderr, unless `quiet` or PATH is "-" (standard output).
void say_wrote(const std::string& command, const std::string& path, bool quiet);

/// io::read_scene(), with the scene's warnings (a valid but implausible scene) on stderr.
lumped::Scene load_scene(const std::string& path, io::SceneContent content = io::SceneContent::transmission);

/// `PATH=TEXT` of the flag `option` split into the scene key at PATH (checked against `scene`)
/// and TEXT; io::InputError naming the flag otherwise.
std::pair<lumped::SceneKey, std::string> scene_key_and_value(const lumped::Scene& scene, const std::string& option,
                                                             const std::string& text);
/// The band `text` of the flag `flag`: "FROM:TO" (Hz, 0 <= FROM < TO), or "TO" alone for
/// `lowest`:TO; io::InputError "--band: TEXT: rule" otherwise.
std::pair<double, double> band_of(const std::string& flag, const std::string& text, double lowest);
/// `text` as a number (all of it); io::InputError naming `option` otherwise.
double number_of(const std::string& option, const std::string& text);


/// A CLI11 check: a whole number >= 1, else "N: must be >= 1 (`meaning`)".
CLI::Validator count_at_least_one(const std::string& meaning);
/// A CLI11 check: a whole number in [lo, hi], else "N: must lie in lo..hi".
CLI::Validator whole_number_in(long long lo, long long hi);
/// A CLI11 check: one of `names`, else "X: must be one of a, b, c".
CLI::Validator one_of(const std::vector<std::string>& names);
/// A CLI11 check: a finite number for which `ok` holds, else "X: `rule`" (e.g. "must be > 0 m").
CLI::Validator number_rule(const std::string& rule, const std::function<bool(double)>& ok);

/// Parses the command line; when parsing ends the run (--help, --version, a parse error: one
/// line and "Run 'gearvib COMMAND --help' for usage." naming the command, kExitBadInput)
/// returns the exit status, else nothing.
std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv);

/// Options of `gearvib modes`.
struct ModesOptions {
  std::string scene;
  std::string json, csv;
  std::string plot;         ///< prefix of the mode-shape pictures ("" none)
  std::string vtu, pvd;     ///< the shapes as solids for ParaView: one file, or a series of one file per mode
  std::string shaft_model;  ///< "", "timoshenko" or "rigid"
  std::vector<std::string> sets;  ///< PATH=VALUE applied to the scene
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
  std::string csv, json, svg;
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
  double rpm = 0.0;                     ///< the operating speed marked on the diagram; 0: the scene's, if any
  double min_share = 0.05;              ///< crossings listed and marked from this mesh strain-energy share
  std::vector<int> harmonics;
  std::string csv, json, svg, shaft_model;
  std::vector<std::string> sets;  ///< PATH=VALUE applied to the scene
  bool quiet = false;
};

void add_campbell_command(CLI::App& app, CampbellOptions& options);
int run_campbell(const CampbellOptions& options);

/// Options of `gearvib init`.
struct InitOptions {
  std::string file;
  int meshes = 1;
  bool quiet = false;
};

void add_init_command(CLI::App& app, InitOptions& options);
int run_init(const InitOptions& options);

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
