#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/core/output.hpp"

namespace gearvib::app {

void add_response_command(CLI::App& app, ResponseCommandOptions& o) {
  auto* cmd = app.add_subcommand("response", "forced response to transmission error: mesh forces, "
                                             "transmission error, any coordinate, mesh power");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--from", o.from, "first x value, Hz (default 10)");
  cmd->add_option("--to", o.to, "last x value, Hz (default: 5000, or 20 % past the highest mode holding >= 5 % mesh strain energy)");
  cmd->add_option("--points", o.points, "number of x values (default 1000)");
  cmd->add_option("--step", o.step, "x step, Hz (overrides --points)");
  cmd->add_option("--axis", o.axis, "x is the mesh-1 mesh frequency (mesh: harmonic k of mesh j at "
                                    "k f_m,j) or the excitation frequency of every component")
      ->check(one_of({"mesh", "excitation"}));
  cmd->add_option("--method", o.method, "modal expansion or direct solution")
      ->check(one_of({"modal", "direct"}));
  cmd->add_option("--modes", o.modes, "modal: keep the lowest N modes, rigid-body modes counted (default all)")
      ->check(count_at_least_one("the lowest N modes, rigid-body modes counted; omit it for all"));
  cmd->add_option("--output", o.outputs,
                  "force:I, delta:I, disp:LABEL, vel:LABEL, acc:LABEL, tangential_acc:BODY "
                  "(repeatable; default force:I of every mesh)");
  cmd->add_option("--excite", o.excite, "excite mesh I alone (1-based; default all meshes)")
      ->check(count_at_least_one("a mesh number, 1-based; omit it for all meshes"));
  cmd->add_option("--harmonics", o.harmonics, "only these harmonics k (default all in the scene)")->delimiter(',');
  cmd->add_flag("--unit-error", o.unit_error,
                "1 m error amplitude (phases kept): results per unit error; without error tables, "
                "harmonic 1 of every mesh");
  cmd->add_option("--damping", o.damping, "modal damping ratio (default the scene's [damping])");
  cmd->add_option("--csv", o.csv, "write x and every output's magnitude as CSV");
  cmd->add_option("--json", o.json, "write x, every output's magnitude and peak, the mesh powers and the modes not reached as JSON");
  cmd->add_option("--svg", o.svg, "write a log-magnitude plot of the outputs");
  cmd->add_option("--set", o.sets, "PATH=VALUE: change a numeric scene key first (repeatable), "
                                  "e.g. mesh[2].transmission_error.phase=90 or rotation=-1");
  cmd->add_option("--family", o.family, "PATH=FROM:TO:STEP: one curve per value of a scene key");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

namespace {

/// The library's request for one curve of the command.
lumped::ResponseRequest response_request(const ResponseCommandOptions& o, lumped::Axis axis, const lumped::Scene& scene,
                                         const Eigen::VectorXd& x_hz) {
  lumped::ResponseRequest request;
  request.axis = axis;
  request.x_hz = x_hz;
  request.excite = o.excite - 1;
  request.harmonics = o.harmonics;
  request.unit_error = o.unit_error;
  request.outputs = o.outputs;
  request.options.method = o.method == "direct" ? lumped::ResponseMethod::direct : lumped::ResponseMethod::modal;
  request.options.n_modes = o.modes;
  const double zeta = o.damping >= 0.0 ? o.damping : scene.modal_ratio.value_or(-1.0);
  if (!(zeta >= 0.0 && zeta < 1.0))
    throw io::InputError("--damping: " + (o.damping >= 0.0 ? io::format_number(o.damping) : std::string("none")) +
                         ": a forced response needs a damping ratio in [0, 1), from --damping or [damping] modal_ratio in " +
                         o.scene);
  request.options.damping_ratio = zeta;
  return request;
}

/// --to when it is not given: 5000 Hz, or past every mode that transmission error excites.
double default_to(const ResponseCommandOptions& o, const lumped::Scene& base, lumped::Axis axis) {
  if (const auto issue = lumped::first_validation_issue(base)) throw io::InputError(o.scene + ": " + issue->sentence);
  try {
    return lumped::response_reach(base, response_request(o, axis, base, {}), 5000.0);
  } catch (const io::InputError&) {
    return 5000.0;  // the response reports the request's error, with its flag
  }
}

/// A result's unit with --unit-error: per metre of error amplitude.
std::string per_error(const std::string& unit, bool unit_error) {
  if (!unit_error) return unit;
  return (unit.find('/') == std::string::npos ? unit : "(" + unit + ")") + "/m";
}
/// The mesh powers' unit: W, or per square metre of error amplitude with --unit-error.
const char* power_unit(bool unit_error) { return unit_error ? "W/m^2" : "W"; }

/// One curve of --json: `family` (the key and its value) when there is one, every output's
/// magnitude and peak, the mesh powers and the mesh modes the x range does not reach.
nlohmann::ordered_json curve_json(const lumped::ResponseCurves& curves, const Eigen::VectorXd& x, bool unit_error,
                                  const std::optional<std::pair<std::string, double>>& family) {
  nlohmann::ordered_json outputs = nlohmann::ordered_json::array(), outside = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < curves.outputs.size(); ++k) {
    const Eigen::VectorXd m = curves.magnitude.row(static_cast<Eigen::Index>(k)).transpose();
    outputs.push_back({{"label", curves.outputs[k].label}, {"unit", per_error(curves.outputs[k].unit, unit_error)},
                       {"peak", curves.peak[k]}, {"peak_hz", x(curves.peak_at[k])},
                       {"magnitude", std::vector<double>(m.data(), m.data() + m.size())}});
  }
  for (const lumped::MeshMode& m : curves.outside) outside.push_back({{"mode", m.mode + 1}, {"hz", m.hz}, {"mesh_share", m.mesh_share}});
  nlohmann::ordered_json curve;
  if (family) curve[family->first] = family->second;
  curve["outputs"] = outputs;
  curve["mesh_power"] = curves.mesh_power;
  curve["total_power"] = curves.total_power;
  curve["power_unit"] = power_unit(unit_error);
  curve["not_reached"] = outside;
  return curve;
}

/// The plot's marks: each mesh mode where harmonic 1 or 2 meets it (the higher ones crowd the
/// low end of the axis).
std::vector<io::Mark> resonance_marks(const lumped::ResponseCurves& curves) {
  std::vector<io::Mark> marks;
  for (const lumped::Resonance& m : curves.resonances)
    if (m.harmonic <= 2) marks.push_back({m.x_hz, "mode " + std::to_string(m.mode + 1) + (m.harmonic > 1 ? ", k = 2" : "")});
  return marks;
}

}  // namespace

int run_response(const ResponseCommandOptions& o) {
  for (const std::string& out : {o.csv, o.json, o.svg})
    if (!out.empty()) io::check_output_path(out, {o.scene});
  lumped::Scene base = load_scene(o.scene);
  apply_sets(base, o.sets);
  std::optional<lumped::SceneKey> family;
  std::vector<double> family_values{0.0};
  if (!o.family.empty()) {
    auto [key, range] = scene_key_and_value(base, "--family", o.family);
    family = key;
    try {
      family_values = lumped::parse_range(range);
    } catch (const std::invalid_argument& e) {
      throw io::InputError("--family: " + io::printable(o.family) + ": " + e.what());
    }
    if (family_values.size() > 50) throw io::InputError("--family: " + io::printable(o.family) + ": at most 50 curves");
  }
  const lumped::Axis axis = o.axis == "excitation" ? lumped::Axis::excitation : lumped::Axis::mesh_frequency;
  const double to = o.to > 0.0 ? o.to : default_to(o, base, axis);
  Eigen::VectorXd x;
  try {
    x = lumped::frequency_grid(o.from, to, o.points, o.step, {"--from", "--to", "--points"});
  } catch (const io::InputError& e) {
    throw flag_error(e, {}, "");
  }
  const std::string x_name = axis == lumped::Axis::excitation ? "excitation frequency" : "mesh-1 mesh frequency";
  std::vector<io::Series> series;
  std::vector<std::string> units, series_unit;
  std::ostringstream summary;
  nlohmann::ordered_json json_curves = nlohmann::ordered_json::array();
  io::PlotOptions plot;  // log magnitude; the marks: where the mesh modes are excited (one curve: its scene's modes)
  plot.log_y = true;
  double zeta = 0.0;
  for (std::size_t curve = 0; curve < family_values.size(); ++curve) {
    const double value = family_values[curve];
    lumped::Scene scene = base;
    std::string suffix;
    if (family) {
      try {
        family->set(scene, value);
      } catch (const std::invalid_argument& e) {
        throw io::InputError("--family: " + io::printable(o.family) + ": " + e.what());
      }
      suffix = " @ " + family->path + "=" + io::format_number(value);
    }
    if (const auto issue = lumped::first_validation_issue(scene)) throw io::InputError(o.scene + suffix + ": " + issue->sentence);
    const lumped::ResponseRequest request = response_request(o, axis, scene, x);
    zeta = request.options.damping_ratio;
    lumped::ResponseCurves curves;
    try {
      curves = lumped::response_curves(scene, request);
    } catch (const io::InputError& e) {
      static const std::map<std::string, std::string> flag_of{
          {"ResponseRequest::excite", "--excite"}, {"ResponseRequest::outputs", "--output"},
          {"ResponseRequest::unit_error", "--unit-error"}, {"ResponseOptions::damping_ratio", "--damping"},
          {"ResponseOptions::n_modes", "--modes"}};
      throw flag_error(e, flag_of, o.scene + suffix);
    }
    if (!report_modal_status(curves.modes, o.scene + suffix)) return kExitFailure;
    if (family_values.size() == 1) {
      plot.marks_legend = "mesh modes met by harmonic k = 1, 2";
      plot.marks = resonance_marks(curves);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%d components, %d points from %g to %g Hz (%s), %s method, zeta = %g%s\n",
                  curves.n_components, static_cast<int>(x.size()), x(0), x(x.size() - 1), x_name.c_str(),
                  o.method.c_str(), zeta, suffix.c_str());
    summary << line;
    for (const lumped::MeshMode& m : curves.outside) {
      std::snprintf(line, sizeof line,
                    "  not reached: mode %d (%.1f Hz) holds %.0f %% of its strain energy in the meshes; the range ends at %g Hz\n",
                    m.mode + 1, m.hz, 100.0 * m.mesh_share, x(x.size() - 1));
      summary << line;
    }
    for (std::size_t k = 0; k < curves.outputs.size(); ++k) {
      const lumped::Output& out = curves.outputs[k];
      const std::string unit = per_error(out.unit, o.unit_error);
      series.push_back({out.label + suffix + " [" + unit + "]", x, curves.magnitude.row(static_cast<Eigen::Index>(k)).transpose()});
      series.back().colour = static_cast<int>((k + curves.outputs.size() * curve) % 10);  // one colour per curve across the stacked plots
      series_unit.push_back(unit);
      if (std::find(units.begin(), units.end(), unit) == units.end()) units.push_back(unit);
      std::snprintf(line, sizeof line, "  %-28s peak %.4g %s at %.2f Hz\n", out.label.c_str(), curves.peak[k], unit.c_str(),
                    x(curves.peak_at[k]));
      summary << line;
    }
    for (std::size_t i = 0; i < curves.mesh_power.size(); ++i) {
      std::snprintf(line, sizeof line, "  mesh power P_m,%d = %.4g %s over the x range\n", static_cast<int>(i + 1),
                    curves.mesh_power[i], power_unit(o.unit_error));
      summary << line;
    }
    std::snprintf(line, sizeof line, "  total mesh power P_m = %.4g %s\n", curves.total_power, power_unit(o.unit_error));
    summary << line;
    if (!o.json.empty())
      json_curves.push_back(curve_json(curves, x, o.unit_error,
                                       family ? std::make_optional(std::make_pair(family->path, value)) : std::nullopt));
  }

  if (!o.csv.empty()) {
    const char* x_column = axis == lumped::Axis::excitation ? "excitation_frequency_hz" : "mesh1_frequency_hz";
    io::write_output(o.csv, io::series_table(x_column, x, series).csv(), {o.scene});
    say_wrote("response", o.csv, o.quiet);
  }
  if (!o.json.empty()) {
    const nlohmann::ordered_json j = {{"scene", o.scene},
                                      {"axis", o.axis},
                                      {"method", o.method},
                                      {"damping_ratio", zeta},
                                      {"x_hz", std::vector<double>(x.data(), x.data() + x.size())},
                                      {"curves", json_curves}};
    io::write_output(o.json, j.dump(1) + "\n", {o.scene});
    say_wrote("response", o.json, o.quiet);
  }
  if (!o.svg.empty()) {
    // one plot per unit, stacked: N and m/s^2 never share an axis
    const std::string title = (base.title.empty() ? o.scene : base.title) + " (zeta = " + io::format_number(zeta) + ")";
    std::vector<std::string> pictures;
    for (const auto& s : series) plot.legend_chars = std::max(plot.legend_chars, s.label.size());  // one x axis for all
    for (const auto& unit : units) {
      std::vector<io::Series> same;
      for (std::size_t k = 0; k < series.size(); ++k)
        if (series_unit[k] == unit) same.push_back(series[k]);
      pictures.push_back(io::line_plot_svg(title, x_name + " (Hz)", "magnitude (" + unit + ")", same, plot));
    }
    io::write_output(o.svg, io::stack_svg(pictures), {o.scene});
    say_wrote("response", o.svg, o.quiet);
  }
  if (!o.quiet) std::cout << summary.str();
  return kExitSuccess;
}

}  // namespace gearvib::app
