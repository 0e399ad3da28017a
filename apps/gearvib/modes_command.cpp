#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/vtk.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/shape_svg.hpp"
#include "gearvib/lumped/shape_vtu.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_modes_command(CLI::App& app, ModesOptions& o) {
  auto* cmd = app.add_subcommand("modes", "natural frequencies, mode shapes and Table-1 "
                                          "classification of the lumped model");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--json", o.json, "write frequencies, shapes and classification as JSON");
  cmd->add_option("--csv", o.csv, "write the frequency/classification table as CSV");
  cmd->add_option("--svg,--plot", o.plot,
                  "write PREFIXmode_NN.svg per flexible mode: the bodies on their layout, displaced "
                  "and rotated by the mode, in an end and a side view (the prefix's folder is created)");
  cmd->add_option("--vtu", o.vtu, "write every mode shape as VTU (ParaView): the bodies as discs, the counter-shafts as tubes, "
                                  "point vectors mode_NN");
  cmd->add_option("--pvd", o.pvd, "write FILE.pvd and FILE_mode_NN.vtu per flexible mode (vector 'displacement'): "
                                  "ParaView's time control steps from mode to mode");
  cmd->add_option("--set", o.sets, "PATH=VALUE: change a numeric scene key first (repeatable), e.g. mesh[1].stiffness=2e8");
  cmd->add_option("--shaft-model", o.shaft_model, "model every counter-shaft as this")
      ->check(one_of(lumped::names<lumped::ShaftModel>()));
  cmd->add_flag("--raw-entries", o.raw_entries,
                "classify on raw eigenvector entries (the paper's) instead of arc lengths r*theta");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

/// The file `gearvib modes --plot PREFIX` writes for mode m (0-based, rigid modes counted).
std::string mode_plot_path(const std::string& prefix, int m) { return prefix + io::mode_name(m) + ".svg"; }

/// --vtu and --pvd: the lumped shapes as solids, each mode's frequency as field data.
void write_shape_solids(const ModesOptions& o, const lumped::GearTrain& train, const lumped::System& system,
                        const lumped::ModalResult& modes) {
  const Eigen::MatrixXd full = lumped::expand(system, modes.shapes);
  const io::VtuGrid solids = io::lumped_solids(train);
  const auto n = static_cast<int>(modes.frequencies_hz.size());
  if (!o.vtu.empty()) {  // every mode, rigid-body ones too: mode_NN and frequency_hz[NN - 1] as in the FE's VTU
    io::VtuGrid g = solids;
    for (int m = 0; m < n; ++m)
      g.vectors.emplace_back(io::mode_name(m), io::lumped_grid_displacement(solids, train, system, full.col(m)));
    g.fields.emplace_back("frequency_hz", std::vector<double>(modes.frequencies_hz.data(), modes.frequencies_hz.data() + n));
    io::write_output(o.vtu, io::vtu_text(g), {o.scene});
    say_wrote("modes", o.vtu, o.quiet);
  }
  if (!o.pvd.empty()) {
    std::vector<int> flexible;
    for (int m = modes.n_rigid; m < n; ++m) flexible.push_back(m);
    io::write_mode_series(o.pvd, flexible, [&](int m) {
      io::VtuGrid g = solids;
      g.vectors.emplace_back("displacement", io::lumped_grid_displacement(solids, train, system, full.col(m)));
      g.fields.emplace_back("frequency_hz", std::vector<double>{modes.frequencies_hz(m)});
      return io::vtu_text(g);
    }, {o.scene});
    say_wrote("modes", o.pvd + " (and " + std::to_string(flexible.size()) + " .vtu files beside it)", o.quiet);
  }
}

int run_modes(const ModesOptions& o) {
  for (const std::string& out : {o.json, o.csv, o.vtu})
    if (!out.empty()) io::check_output_path(out, {o.scene});
  if (!o.pvd.empty()) io::check_mode_series_path(o.pvd, {o.scene});
  lumped::Scene scene = load_scene(o.scene);
  apply_sets(scene, o.sets);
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
  say_wrote("modes", o.json, o.quiet);
  if (!o.csv.empty()) io::write_output(o.csv, io::modes_csv(report), {o.scene});
  say_wrote("modes", o.csv, o.quiet);
  if (!o.plot.empty()) {
    std::vector<std::string> names;
    for (int m = modes.n_rigid; m < modes.frequencies_hz.size(); ++m) names.push_back(mode_plot_path("", m));
    io::prepare_output_prefix(o.plot, names, {o.scene});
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
    if (!names.empty())
      say_wrote("modes", mode_plot_path(o.plot, modes.n_rigid) + " ... " +
                             std::filesystem::path(mode_plot_path(o.plot, static_cast<int>(modes.frequencies_hz.size()) - 1)).filename().string() +
                             " (" + std::to_string(names.size()) + " files)",
                o.quiet);
  }
  if (!o.vtu.empty() || !o.pvd.empty()) write_shape_solids(o, train, system, modes);
  if (!o.quiet) std::cout << io::modes_table(report);
  return kExitSuccess;
}

}  // namespace gearvib::app
