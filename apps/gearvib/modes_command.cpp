#include <iostream>

#include "commands.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/shape_svg.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_modes_command(CLI::App& app, ModesOptions& o) {
  auto* cmd = app.add_subcommand("modes", "natural frequencies, mode shapes and Table-1 "
                                          "classification of the lumped model");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--json", o.json, "write frequencies, shapes and classification as JSON");
  cmd->add_option("--csv", o.csv, "write the frequency/classification table as CSV");
  cmd->add_option("--plot", o.plot,
                  "write PREFIXmode_NN.svg per flexible mode: the bodies on their layout, displaced "
                  "and rotated by the mode, in an end and a side view");
  cmd->add_option("--shaft-model", o.shaft_model, "model every counter-shaft as this")
      ->check(CLI::IsMember(lumped::names<lumped::ShaftModel>()));
  cmd->add_flag("--raw-entries", o.raw_entries,
                "classify on raw eigenvector entries (the paper's) instead of arc lengths r*theta");
  cmd->add_flag("-q,--quiet", o.quiet, "do not print the table");
}

/// The file `gearvib modes --plot PREFIX` writes for mode m (0-based, rigid modes counted).
std::string mode_plot_path(const std::string& prefix, int m) { return prefix + io::format("mode_%02.0f.svg", m + 1.0); }

int run_modes(const ModesOptions& o) {
  for (const std::string& out : {o.json, o.csv})
    if (!out.empty()) io::check_output_path(out, {o.scene});
  if (!o.plot.empty()) io::check_output_path(mode_plot_path(o.plot, 0), {o.scene});
  lumped::Scene scene = io::read_scene(o.scene);
  if (const auto model = lumped::from_string<lumped::ShaftModel>(o.shaft_model))
    scene = lumped::with_shaft_model(scene, *model);
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const lumped::System system = lumped::assemble(train);
  const lumped::ModalResult modes = lumped::solve_modes(system);
  if (!report_modal_status(modes, o.scene)) return kExitFailure;
  lumped::ClassifyOptions classify;
  classify.arc_length = !o.raw_entries;
  const auto classes = lumped::classify_modes(system, modes, classify);

  io::ModesReport report{scene.title, o.scene, &system, &modes, &classes, train.n_rigid_shafts()};
  if (!o.json.empty()) io::write_output(o.json, io::modes_json(report), {o.scene});
  if (!o.csv.empty()) io::write_output(o.csv, io::modes_csv(report), {o.scene});
  if (!o.plot.empty()) {
    const Eigen::MatrixXd full = lumped::expand(system, modes.shapes);
    std::vector<std::pair<int, std::string>> legend;
    for (const std::string& name : io::outline_part_names(train)) legend.emplace_back(static_cast<int>(legend.size()), name);
    for (int m = modes.n_rigid; m < modes.frequencies_hz.size(); ++m) {
      const lumped::ModeClass& c = classes[static_cast<std::size_t>(m)];
      io::ShapeRow row{"lumped model, rigid bodies", io::lumped_wires(train, system, full.col(m)), legend};
      const std::string title = scene.title + ": mode " + std::to_string(m + 1) + ", " +
                                io::format("%.2f", modes.frequencies_hz(m)) + " Hz (" + c.dominant_name() + ")";
      io::write_output(mode_plot_path(o.plot, m),
                       io::shape_svg(title, {"grey: at rest; colour: displaced by the mode (largest motion 8 % of the layout's size)"}, {row}),
                       {o.scene});
    }
  }
  if (!o.quiet) std::cout << io::modes_table(report);
  return kExitSuccess;
}

}  // namespace gearvib::app
