#include <algorithm>
#include <cstdio>
#include <iostream>
#include <set>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/lumped/campbell.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::app {


void add_campbell_command(CLI::App& app, CampbellOptions& o) {
  auto* cmd = app.add_subcommand("campbell", "Campbell (interference) diagram: natural frequencies against input speed "
                                             "with every mesh's harmonics k f_m,j over them, and their crossings");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--from-rpm", o.from_rpm, "lowest input speed, rpm (default 0)")
      ->check(number_rule("must be >= 0 rpm", [](double v) { return v >= 0.0; }));
  cmd->add_option("--to-rpm", o.to_rpm, "highest input speed, rpm (default 1.5 x the operating speed, --rpm or [operating] input_speed_rpm, else 6000)")
      ->check(number_rule("must be > 0 rpm", [](double v) { return v > 0.0; }));
  cmd->add_option("--rpm", o.rpm, "mark this operating speed, rpm, on the diagram (default [operating] input_speed_rpm)")
      ->check(number_rule("must be > 0 rpm", [](double v) { return v > 0.0; }));
  cmd->add_option("--harmonics", o.harmonics, "mesh harmonics k (default: the scene's transmission-error harmonics, else 1,2,3)")
      ->delimiter(',')
      ->check(count_at_least_one("a harmonic number"));
  cmd->add_option("--min-share", o.min_share,
                  "list and mark the crossings whose mesh holds at least this share of the mode's strain energy (default 0.05)")
      ->check(number_rule("must lie in [0, 1]", [](double v) { return v >= 0.0 && v <= 1.0; }));
  cmd->add_option("--csv", o.csv, "write every crossing as CSV");
  cmd->add_option("--json", o.json, "write the modes, the meshes' harmonics and every crossing as JSON");
  cmd->add_option("--set", o.sets, "PATH=VALUE: change a numeric scene key first (repeatable), e.g. mesh[1].stiffness=2e8");
  cmd->add_option("--svg", o.svg, "write the diagram as SVG");
  cmd->add_option("--shaft-model", o.shaft_model, "model every counter-shaft as this")
      ->check(one_of(lumped::names<lumped::ShaftModel>()));
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

namespace {

/// The meshes' harmonic lines of the diagram, one per rate k f_m,j / rpm: lines of one rate
/// (k f_m,1 = k' f_m,2) are drawn once and named for all, so that none hides another; each is
/// named at its end too ("m1 2x", "m1,m2 2x", or "m1 2x = m2 1x" where the meshes' harmonics
/// differ). Each ends at the top speed or where it leaves the diagram's top, whichever is first.
std::vector<io::Series> harmonic_lines(const lumped::Campbell& c) {
  struct Line {
    double rate;
    io::Series series;
    std::vector<std::pair<int, int>> on_it;  // (mesh, harmonic)
  };
  std::vector<Line> lines;
  for (std::size_t j = 0; j < c.mesh_hz_per_rpm.size(); ++j)
    for (std::size_t h = 0; h < c.harmonics.size(); ++h) {
      const int k = c.harmonics[h];
      const double rate = k * c.mesh_hz_per_rpm[j], end = std::min(c.to_rpm, c.max_hz / rate);
      if (end <= c.from_rpm) continue;  // wholly above the diagram
      const std::string name = "mesh " + std::to_string(j + 1) + ", " + std::to_string(k) + " x f_m";
      const auto same = std::find_if(lines.begin(), lines.end(), [&](const Line& l) { return std::abs(l.rate - rate) <= 1e-9 * rate; });
      if (same != lines.end()) {
        same->series.label += " = " + name;
        same->on_it.emplace_back(static_cast<int>(j), k);
        continue;
      }
      const Eigen::Vector2d speeds(c.from_rpm, end);
      io::Series s{name, speeds, speeds * rate};
      s.colour = static_cast<int>(j);
      s.dashed = h > 0;
      lines.push_back({rate, s, {{static_cast<int>(j), k}}});
    }
  std::vector<io::Series> out;
  for (Line& line : lines) {
    const auto& pairs = line.on_it;
    const bool one_k = std::all_of(pairs.begin(), pairs.end(), [&](const auto& p) { return p.second == pairs.front().second; });
    std::string tag;
    if (one_k) {  // "2x", "m1 2x", "m1,m2 2x"
      for (const auto& [j, k] : pairs) tag += (tag.empty() ? "m" : ",m") + std::to_string(j + 1);
      tag = (c.mesh_hz_per_rpm.size() > 1 ? tag + " " : std::string()) + std::to_string(pairs.front().second) + "x";
    } else {  // "m1 2x = m2 1x"
      for (const auto& [j, k] : pairs) tag += (tag.empty() ? "m" : " = m") + std::to_string(j + 1) + " " + std::to_string(k) + "x";
    }
    line.series.end_label = tag;
    out.push_back(std::move(line.series));
  }
  return out;
}

}  // namespace

int run_campbell(const CampbellOptions& o) {
  for (const std::string& out : {o.csv, o.json, o.svg})
    if (!out.empty()) io::check_output_path(out, {o.scene});
  lumped::Scene scene = load_scene(o.scene);
  apply_sets(scene, o.sets);
  if (const auto model = lumped::from_string<lumped::ShaftModel>(o.shaft_model)) scene = lumped::with_shaft_model(scene, *model);
  const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
  const lumped::ModalResult modes = lumped::solve_modes(system);
  if (!report_modal_status(modes, o.scene)) return kExitFailure;
  const auto classes = lumped::classify_modes(system, modes);
  std::vector<int> harmonics = o.harmonics;
  if (harmonics.empty()) {
    std::set<int> in_scene;
    for (const auto& m : scene.meshes)
      for (const auto& e : m.transmission_error) in_scene.insert(e.harmonic);
    harmonics = in_scene.empty() ? std::vector<int>{1, 2, 3} : std::vector<int>(in_scene.begin(), in_scene.end());
  }
  const double rpm = o.rpm > 0.0 ? o.rpm : scene.input_speed_rpm.value_or(0.0);  // the operating speed, 0 none
  const double to = o.to_rpm > 0.0 ? o.to_rpm : rpm > 0.0 ? 1.5 * rpm : 6000.0;
  lumped::Campbell c;
  try {
    c = lumped::campbell(scene, modes, classes, o.from_rpm, to, harmonics);
  } catch (const io::InputError& e) {
    throw flag_error(e, {{"CampbellOptions::to_rpm", "--to-rpm"}, {"CampbellOptions::harmonics", "--harmonics"}}, o.scene);
  }

  io::Table table;
  table.header = {"speed_rpm", "mode", "frequency_hz", "mesh", "harmonic", "mesh_strain_energy_share"};
  for (const auto& x : c.crossings)
    table.rows.push_back({io::format_number(x.rpm), std::to_string(x.mode + 1), io::format_number(x.frequency_hz),
                          std::to_string(x.mesh + 1), std::to_string(x.harmonic), io::format_number(x.mesh_energy_share)});
  if (!o.csv.empty()) io::write_output(o.csv, table.csv(), {o.scene});
  say_wrote("campbell", o.csv, o.quiet);
  if (!o.json.empty()) {
    nlohmann::ordered_json modes_json = nlohmann::ordered_json::array(), crossings = nlohmann::ordered_json::array();
    for (std::size_t r = 0; r < c.modes.size(); ++r) modes_json.push_back({{"mode", c.modes[r] + 1}, {"frequency_hz", c.frequencies_hz[r]}});
    for (const auto& x : c.crossings)
      crossings.push_back({{"speed_rpm", x.rpm}, {"mode", x.mode + 1}, {"frequency_hz", x.frequency_hz}, {"mesh", x.mesh + 1},
                           {"harmonic", x.harmonic}, {"mesh_strain_energy_share", x.mesh_energy_share}});
    const nlohmann::ordered_json j = {{"scene", o.scene},           {"from_rpm", c.from_rpm},   {"to_rpm", c.to_rpm},
                                      {"harmonics", c.harmonics},   {"mesh_hz_per_rpm", c.mesh_hz_per_rpm},
                                      {"min_share", o.min_share},   {"modes", modes_json},      {"crossings", crossings}};
    io::write_output(o.json, j.dump(1) + "\n", {o.scene});
    say_wrote("campbell", o.json, o.quiet);
  }
  if (!o.svg.empty()) {
    std::vector<io::Series> series;
    const Eigen::Vector2d speeds(c.from_rpm, c.to_rpm);
    for (std::size_t r = 0; r < c.modes.size(); ++r) {
      io::Series s{r == 0 ? "natural frequencies (lumped)" : "", speeds, Eigen::Vector2d::Constant(c.frequencies_hz[r])};
      s.colour = 7;
      series.push_back(s);
    }
    for (io::Series& line : harmonic_lines(c)) series.push_back(std::move(line));
    io::Series strong{"crossing: the mesh holds >= " + io::percent(o.min_share) + " of the mode's strain energy", {}, {}},
        weak{"other crossings", {}, {}};
    strong.line = weak.line = false;
    strong.square = true;
    strong.colour = 1;
    weak.colour = 7;
    std::vector<double> sx, sy, wx, wy;
    for (const auto& x : c.crossings) {
      auto& xs = x.mesh_energy_share >= o.min_share ? sx : wx;
      auto& ys = x.mesh_energy_share >= o.min_share ? sy : wy;
      xs.push_back(x.rpm);
      ys.push_back(x.frequency_hz);
    }
    strong.x = Eigen::Map<const Eigen::VectorXd>(sx.data(), static_cast<Eigen::Index>(sx.size()));
    strong.y = Eigen::Map<const Eigen::VectorXd>(sy.data(), static_cast<Eigen::Index>(sy.size()));
    weak.x = Eigen::Map<const Eigen::VectorXd>(wx.data(), static_cast<Eigen::Index>(wx.size()));
    weak.y = Eigen::Map<const Eigen::VectorXd>(wy.data(), static_cast<Eigen::Index>(wy.size()));
    if (!wx.empty()) series.push_back(weak);
    if (!sx.empty()) series.push_back(strong);
    io::PlotOptions plot;
    if (rpm > 0.0) {
      plot.marks.push_back({rpm, "operating speed " + io::format("%g", rpm) + " rpm"});
      plot.marks_legend = "operating speed";
    }
    io::write_output(o.svg,
                     io::line_plot_svg((scene.title.empty() ? o.scene : scene.title) + ": Campbell diagram",
                                       "input speed (rpm)", "frequency (Hz)", series, plot),
                     {o.scene});
    say_wrote("campbell", o.svg, o.quiet);
  }
  if (!o.quiet) {
    int strong = 0;
    for (const auto& x : c.crossings) strong += x.mesh_energy_share >= o.min_share;
    std::printf("%s: %zu flexible modes up to %.0f Hz, meshes' harmonics %s over %.0f-%.0f rpm: %zu crossings; the %d "
                "where the mesh holds >= %s of the mode's strain energy:\n",
                o.scene.c_str(), c.modes.size(), c.frequencies_hz.empty() ? 0.0 : c.frequencies_hz.back(),
                [&] {
                  std::string k;
                  for (int h : c.harmonics) k += (k.empty() ? "" : ",") + std::to_string(h);
                  return k;
                }().c_str(),
                c.from_rpm, c.to_rpm, c.crossings.size(), strong, io::percent(o.min_share).c_str());
    std::printf("%10s %5s %10s %5s %3s  %s\n", "rpm", "mode", "f (Hz)", "mesh", "k", "mesh strain energy");
    for (const auto& x : c.crossings)
      if (x.mesh_energy_share >= o.min_share)
        std::printf("%10.1f %5d %10.2f %5d %3d  %5.1f %%\n", x.rpm, x.mode + 1, x.frequency_hz, x.mesh + 1, x.harmonic,
                    100.0 * x.mesh_energy_share);
  }
  return kExitSuccess;
}

}  // namespace gearvib::app
