#include "compare_command.hpp"

#include <iostream>
#include <map>

#include "../gearvib/commands.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/comparison.hpp"

namespace gearvib::app {

void add_correlation_flags(CLI::App* cmd, CorrelationFlags& o, const std::string& band_use) {
  // their rules are the library's (studies::ComparisonOptions::validate), checked before any work
  cmd->add_option("--mac-floor", o.mac_floor, "weighted MAC a pair needs, in [0, 1] (default 0.9)");
  cmd->add_option("--tolerance", o.tolerance, "relative frequency tolerance, a fraction in (0, 1) (default 0.03, the paper's +/-3 %)");
  cmd->add_option("--band", o.band,
                  "FROM:TO, Hz: " + band_use + " the lumped modes in this band; TO alone: up to TO (default: every lumped flexible mode)");
  add_fem_overrides(cmd, o.fe, "at most this many FE flexible modes (default: as many as reach the band x (1 + tolerance))");
}

studies::ComparisonOptions comparison_options(const CorrelationFlags& o, const std::string& scene) {
  studies::ComparisonOptions co;
  co.correlation.mac_floor = o.mac_floor;
  co.correlation.tolerance = o.tolerance;
  if (!o.band.empty()) {
    const auto [from, to] = band_of("--band", o.band, 0.0);
    co.correlation.band_min_hz = from, co.correlation.band_max_hz = to;
  }
  co.fe_modes = o.fe.modes;  // --modes: a cap; without it the FE request is sized to reach the band
  try {
    co.validate();
  } catch (const io::InputError& e) {
    static const std::map<std::string, std::string> flag_of{{"CorrelationOptions::mac_floor", "--mac-floor"},
                                                            {"CorrelationOptions::tolerance", "--tolerance"},
                                                            {"CorrelationOptions::band_max_hz", "--band"},
                                                            {"CorrelationOptions::band_min_hz", "--band"},
                                                            {"ComparisonOptions::fe_modes", "--modes"}};
    throw flag_error(e, flag_of, scene);
  }
  return co;
}

void add_compare_command(CLI::App& app, CompareOptions& o) {
  auto* cmd = app.add_subcommand("compare", "correlate the lumped model with the FE model of the same scene: "
                                            "MAC pairing, +/-3 % verdict (exit 0 pass, 1 fail), report");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--report", o.report, "write report.html, report.md, JSON, CSV and SVG into this folder");
  cmd->add_option("--json", o.json, "write the correlation as JSON");
  add_correlation_flags(cmd, o.criteria, "judge");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings (the verdict is the exit status)");
}

int run_compare(const CompareOptions& o) {
  lumped::Scene scene = load_scene(o.scene);
  apply_fem_overrides(o.criteria.fe, scene);
  studies::ComparisonOptions co = comparison_options(o.criteria, o.scene);
  std::vector<std::string> inputs{o.scene};
  if (scene.fem.mesh_file) inputs.push_back(*scene.fem.mesh_file);
  if (!o.json.empty()) io::check_output_path(o.json, inputs);
  if (!o.report.empty()) io::prepare_output_folder(o.report, studies::compare_report_files(), inputs, "report");

  co.progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib compare: " << line << std::endl;
  };
  const studies::Comparison run = studies::compare_models(scene, o.scene, co);
  if (!report_modal_status(run.lumped, o.scene)) return kExitFailure;
  if (run.fe.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": the FE modal solve failed: " << run.fe.message << "\n";
    return kExitFailure;
  }
  if (!o.json.empty()) io::write_output(o.json, studies::correlation_json(run), inputs);
  say_wrote("compare", o.json, o.quiet);
  if (!o.report.empty()) {
    studies::write_compare_report(run, o.report);
    say_wrote("compare", o.report + "/report.html", o.quiet);
  }
  if (!o.quiet) std::cout << studies::correlation_table(run);
  if (!o.quiet) std::cout << (run.correlation.pass ? "PASS: " : "FAIL: ") << run.correlation.summary << "\n";
  return run.correlation.pass ? kExitSuccess : kExitFailure;
}

}  // namespace gearvib::app
