#include "update_command.hpp"

#include <iostream>
#include <map>

#include "../gearvib/commands.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/update_report.hpp"

namespace gearvib::app {

void add_update_command(CLI::App& app, UpdateCommandOptions& o) {
  auto* cmd = app.add_subcommand("update", "fit the lumped model's stiffnesses to the FE modes of the same scene and write the "
                                           "updated scene (exit 0 when it passes, 1 when not)");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--out", o.out, "write updated.toml, update.json and the report into this folder")->required();
  cmd->add_option("--from", o.from, "reuse the FE modes of this correlation JSON of gearvib compare (checked to be this scene's FE model)");
  cmd->add_option("--parameters", o.parameters,
                  "stiffness keys to fit (mesh[1].gear.bearing.y, countershaft[1].bending_stiffness, ...; default: every "
                  "non-zero stiffness)");
  cmd->add_option("--weight", o.weights, "MODE=W: the weight of FE mode MODE (as printed) in the fit (default 1; 0 leaves it out)");
  cmd->add_option("--regularisation", o.regularisation,
                  "weight toward the scene's values: a factor e away counts as this relative frequency error (default 0.01)");
  cmd->add_option("--deadband", o.deadband,
                  "relative frequency differences within +/- this are not fitted (the FE's own error; default 0.01)");
  cmd->add_option("--min-factor", o.min_factor, "lower bound of each factor on the stiffness as written (default 0.01)");
  cmd->add_option("--max-factor", o.max_factor, "upper bound of each factor (default 100)");
  cmd->add_option("--pair-floor", o.pair_floor, "weighted MAC an FE mode needs with a lumped mode to be fitted, in (0, 1] (default 0.8)");
  add_correlation_flags(cmd, o.criteria, "fit and judge");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings (the verdict is the exit status)");
}

namespace {

std::map<int, double> parse_weights(const UpdateCommandOptions& o) {
  std::map<int, double> weights;
  for (const auto& text : o.weights) {
    const auto eq = text.find('=');
    std::size_t used = 0, used_w = 0;
    int mode = 0;
    double w = 0.0;
    try {
      if (eq == std::string::npos) throw std::invalid_argument("");
      mode = std::stoi(text.substr(0, eq), &used);
      w = std::stod(text.substr(eq + 1), &used_w);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || used != eq || used_w != text.size() - eq - 1 || used == 0)
      throw io::InputError("--weight: " + io::printable(text) + ": must be MODE=W (an FE mode number as printed, a weight >= 0)");
    weights[mode] = w;
  }
  return weights;
}

}  // namespace

int run_update(const UpdateCommandOptions& o) {
  lumped::Scene scene = load_scene(o.scene);
  apply_fem_overrides(o.criteria.fe, scene);
  studies::ComparisonOptions co = comparison_options(o.criteria, o.scene);
  studies::UpdateOptions uo;
  uo.parameters = o.parameters;
  uo.weights = parse_weights(o);
  uo.mac_floor = o.pair_floor, uo.regularisation = o.regularisation, uo.deadband = o.deadband, uo.min_factor = o.min_factor, uo.max_factor = o.max_factor;
  try {
    uo.validate();
  } catch (const io::InputError& e) {
    static const std::map<std::string, std::string> flag_of{
        {"UpdateOptions::regularisation", "--regularisation"}, {"UpdateOptions::min_factor", "--min-factor"},
        {"UpdateOptions::max_factor", "--max-factor"},         {"UpdateOptions::weights", "--weight"},
        {"UpdateOptions::mac_floor", "--pair-floor"},         {"UpdateOptions::deadband", "--deadband"}};
    throw flag_error(e, flag_of, o.scene);
  }
  std::vector<std::string> inputs{o.scene};
  if (scene.fem.mesh_file) inputs.push_back(*scene.fem.mesh_file);
  if (!o.from.empty()) inputs.push_back(o.from);
  io::prepare_output_folder(o.out, studies::update_files(), inputs, "output");

  co.progress = [&](const std::string& line) {
    if (!o.quiet) std::cerr << "gearvib update: " << line << std::endl;
  };
  const studies::UpdateRun run = studies::update_model(scene, o.scene, co, uo, o.from);
  if (!report_modal_status(run.before.lumped, o.scene)) return kExitFailure;
  if (run.before.fe.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": the FE modal solve failed: " << run.before.fe.message << "\n";
    return kExitFailure;
  }
  const std::string updated = studies::write_update(run, o.out, inputs);
  say_wrote("update", updated, o.quiet);
  say_wrote("update", o.out + "/update.html", o.quiet);
  if (!o.quiet) std::cout << studies::update_table(run);
  if (run.update.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << o.scene << ": the fit failed: " << run.update.message << "\n";
    return kExitFailure;
  }
  if (!o.quiet) std::cout << (run.after.pass ? "PASS: " : "FAIL: ") << "updated: " << run.after.summary << " (" << updated << ")\n";
  return run.after.pass ? kExitSuccess : kExitFailure;
}

}  // namespace gearvib::app
