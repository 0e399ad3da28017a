#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_response_command(CLI::App& app, ResponseCommandOptions& o) {
  auto* cmd = app.add_subcommand("response", "forced response to transmission error: mesh forces, "
                                             "transmission error, any coordinate, mesh power");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--from", o.from, "first x value, Hz (default 10)");
  cmd->add_option("--to", o.to, "last x value, Hz (default 5000)");
  cmd->add_option("--points", o.points, "number of x values (default 1000)");
  cmd->add_option("--step", o.step, "x step, Hz (overrides --points)");
  cmd->add_option("--axis", o.axis, "x is the mesh-1 mesh frequency (mesh: harmonic k of mesh j at "
                                    "k f_m,j) or the excitation frequency of every component")
      ->check(CLI::IsMember({"mesh", "excitation"}));
  cmd->add_option("--method", o.method, "modal expansion or direct solution")
      ->check(CLI::IsMember({"modal", "direct"}));
  cmd->add_option("--modes", o.modes, "modal: keep the lowest N modes (default all)");
  cmd->add_option("--output", o.outputs,
                  "force:I, delta:I, disp:LABEL, vel:LABEL, acc:LABEL, tangential_acc:BODY "
                  "(repeatable; default force:I of every mesh)");
  cmd->add_option("--excite", o.excite, "excite mesh I alone (1-based; default all meshes)");
  cmd->add_option("--harmonics", o.harmonics, "only these harmonics k (default all in the scene)")->delimiter(',');
  cmd->add_flag("--unit-error", o.unit_error,
                "1 m error amplitude (phases kept): results per unit error; without error tables, "
                "harmonic 1 of every mesh");
  cmd->add_option("--damping", o.damping, "modal damping ratio (default the scene's [damping])");
  cmd->add_option("--csv", o.csv, "write x and every output's magnitude as CSV");
  cmd->add_option("--svg", o.svg, "write a log-magnitude plot of the outputs");
  cmd->add_option("--set", o.sets, "PATH=VALUE: change a numeric scene key first (repeatable), "
                                  "e.g. mesh[2].transmission_error.phase=90 or rotation=-1");
  cmd->add_option("--family", o.family, "PATH=FROM:TO:STEP: one curve per value of a scene key");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors");
}

namespace {

Eigen::VectorXd grid(const ResponseCommandOptions& o) {
  if (!(o.from > 0.0) || !(o.to > o.from))
    throw io::InputError("--from " + lumped::format_number(o.from) + " --to " + lumped::format_number(o.to) +
                         ": need 0 < from < to (Hz)");
  int n = o.points;
  if (o.step > 0.0) n = static_cast<int>(std::floor((o.to - o.from) / o.step + 1e-9)) + 1;
  if (n < 2 || n > 10000000) throw io::InputError("--points " + std::to_string(n) + ": must lie in 2..10000000");
  if (o.step > 0.0) return Eigen::VectorXd::LinSpaced(n, o.from, o.from + (n - 1) * o.step);
  return Eigen::VectorXd::LinSpaced(n, o.from, o.to);
}

}  // namespace

namespace {

/// PATH=TEXT split, with the path checked against the scene.
std::pair<lumped::SceneKey, std::string> key_and_value(const lumped::Scene& scene, const std::string& option,
                                                       const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw io::InputError(option + " " + text + ": expected PATH=VALUE");
  try {
    return {lumped::scene_key(scene, text.substr(0, eq)), text.substr(eq + 1)};
  } catch (const std::invalid_argument& e) {
    throw io::InputError(option + " " + e.what());
  }
}

double number_of(const std::string& option, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw io::InputError(option + " " + text + ": not a number");
}

}  // namespace

int run_response(const ResponseCommandOptions& o) {
  lumped::Scene base = io::read_scene(o.scene);
  try {
    for (const auto& set : o.sets) {
      auto [key, value] = key_and_value(base, "--set", set);
      key.set(base, number_of("--set " + key.path + "=", value));
    }
  } catch (const std::invalid_argument& e) {
    throw io::InputError(std::string("--set ") + e.what());
  }
  std::optional<lumped::SceneKey> family;
  std::vector<double> family_values{0.0};
  if (!o.family.empty()) {
    auto [key, range] = key_and_value(base, "--family", o.family);
    family = key;
    try {
      family_values = lumped::parse_range(range);
    } catch (const std::invalid_argument& e) {
      throw io::InputError("--family " + key.path + ": " + e.what());
    }
    if (family_values.size() > 50) throw io::InputError("--family " + o.family + ": at most 50 curves");
  }
  const lumped::Axis axis = o.axis == "excitation" ? lumped::Axis::excitation : lumped::Axis::mesh_frequency;
  const Eigen::VectorXd x = grid(o);
  const std::string x_name = axis == lumped::Axis::excitation ? "excitation frequency" : "mesh-1 mesh frequency";
  std::vector<io::Series> series;
  std::vector<std::string> units;
  std::ostringstream summary;
  double zeta = 0.0;
  for (double value : family_values) {
    lumped::Scene scene = base;
    std::string suffix;
    if (family) {
      try {
        family->set(scene, value);
      } catch (const std::invalid_argument& e) {
        throw io::InputError(std::string("--family ") + e.what());
      }
      suffix = " @ " + family->path + "=" + lumped::format_number(value);
    }
    if (const auto issue = lumped::first_validation_issue(scene)) throw io::InputError(o.scene + suffix + ": " + issue->sentence);
    zeta = o.damping >= 0.0 ? o.damping : scene.modal_ratio.value_or(-1.0);
    if (!(zeta >= 0.0 && zeta < 1.0))
      throw io::InputError(o.scene + ": damping: a forced response needs [damping] modal_ratio in the scene or "
                           "--damping in [0, 1)");
    if (o.excite < 0 || o.excite > scene.n_meshes())
      throw io::InputError("--excite " + std::to_string(o.excite) + ": must be a mesh 1.." + std::to_string(scene.n_meshes()));
    if (o.unit_error) scene = lumped::with_unit_errors(scene);
    const auto components = lumped::error_components(scene, axis, o.excite - 1, o.harmonics, o.unit_error);
    if (components.empty())
      throw io::InputError(o.scene + ": no transmission error to excite with: add [[mesh.transmission_error]] "
                           "tables, or use --unit-error (check --excite and --harmonics)");
    const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
    const lumped::ModalResult modes = lumped::solve_modes(system);
    if (!report_modal_status(modes, o.scene + suffix)) return kExitFailure;
    std::vector<lumped::Output> outputs;
    try {
      for (const auto& spec : o.outputs) outputs.push_back(lumped::parse_output(system, spec));
      if (outputs.empty())
        for (int i = 1; i <= scene.n_meshes(); ++i) outputs.push_back(lumped::parse_output(system, "force:" + std::to_string(i)));
    } catch (const std::invalid_argument& e) {
      throw io::InputError(std::string("--output ") + e.what());
    }
    std::vector<lumped::Output> all = outputs;  // and δ of every mesh, for the mesh power
    for (int i = 1; i <= scene.n_meshes(); ++i) all.push_back(lumped::parse_output(system, "delta:" + std::to_string(i)));
    lumped::ResponseOptions options;
    options.method = o.method == "direct" ? lumped::ResponseMethod::direct : lumped::ResponseMethod::modal;
    options.n_modes = o.modes;
    options.damping_ratio = zeta;
    const Eigen::MatrixXd magnitude = lumped::response_magnitudes(system, modes, components, all, x, options);
    char line[256];
    std::snprintf(line, sizeof line, "%d components, %d points from %g to %g Hz (%s), %s method, zeta = %g%s\n",
                  static_cast<int>(components.size()), static_cast<int>(x.size()), x(0), x(x.size() - 1),
                  x_name.c_str(), o.method.c_str(), zeta, suffix.c_str());
    summary << line;
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      series.push_back({outputs[k].label + suffix + " [" + outputs[k].unit + "]", x, magnitude.row(k).transpose()});
      if (std::find(units.begin(), units.end(), outputs[k].unit) == units.end()) units.push_back(outputs[k].unit);
      Eigen::Index at = 0;
      const double peak = magnitude.row(k).maxCoeff(&at);
      std::snprintf(line, sizeof line, "  %-28s peak %.4g %s at %.2f Hz\n", outputs[k].label.c_str(), peak,
                    outputs[k].unit.c_str(), x(at));
      summary << line;
    }
    double total = 0.0;
    for (int i = 0; i < scene.n_meshes(); ++i) {
      const double p = lumped::band_power(x, magnitude.row(outputs.size() + i).transpose(), system.mesh_stiffness[i]);
      total += p;
      std::snprintf(line, sizeof line, "  mesh power P_m,%d = %.4g W over the x range\n", i + 1, p);
      summary << line;
    }
    std::snprintf(line, sizeof line, "  total mesh power P_m = %.4g W\n", total);
    summary << line;
  }

  if (!o.csv.empty()) {
    std::ostringstream csv;
    csv << (axis == lumped::Axis::excitation ? "excitation_frequency_hz" : "mesh1_frequency_hz");
    for (const auto& s : series) csv << ',' << s.label;
    csv << '\n';
    for (Eigen::Index p = 0; p < x.size(); ++p) {
      csv << lumped::format_number(x(p));
      for (const auto& s : series) csv << ',' << lumped::format_number(s.y(p));
      csv << '\n';
    }
    io::write_output(o.csv, csv.str(), {o.scene});
  }
  if (!o.svg.empty()) {
    std::string unit_text;
    for (const auto& u : units) unit_text += (unit_text.empty() ? "" : ", ") + u;
    const std::string title = (base.title.empty() ? o.scene : base.title) + " (zeta = " + lumped::format_number(zeta) + ")";
    io::write_output(o.svg, io::line_plot_svg(title, x_name + " (Hz)", "magnitude (" + unit_text + ")", series, true), {o.scene});
  }
  if (!o.quiet) std::cout << summary.str();
  return kExitSuccess;
}

}  // namespace gearvib::app
