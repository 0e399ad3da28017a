#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/lumped/write_modes.hpp"

namespace gearvib::app {

void add_sweep_command(CLI::App& app, SweepCommandOptions& o) {
  auto* cmd = app.add_subcommand("sweep", "1-D or 2-D study over numeric scene keys: natural "
                                          "frequencies, peak mesh forces, mesh powers, output peaks");
  cmd->add_option("scene", o.scene, "scene file (TOML)")->required();
  cmd->add_option("--set", o.sets, "PATH=FROM:TO:STEP, e.g. mesh[3].position_angle=0:360:1 (once or twice)")
      ->required();
  cmd->add_option("--measure", o.measures,
                  "frequencies, peak_force:I, power:I, power, peak:OUTPUT (repeatable)")->required();
  cmd->add_option("--band", o.band, "FROM:TO band of the response measures, Hz; TO alone: from --band-step to TO (default 1000:3000)");
  cmd->add_option("--band-step", o.band_step, "frequency resolution in the band, Hz (default 2)");
  cmd->add_option("--axis", o.axis, "band axis: excitation frequency (default) or mesh-1 mesh frequency")
      ->check(one_of({"mesh", "excitation"}));
  cmd->add_option("--excite", o.excite, "excite mesh I alone (1-based; default all)")
      ->check(count_at_least_one("a mesh number, 1-based; omit it for all meshes"));
  cmd->add_option("--harmonics", o.harmonics, "only these harmonics")->delimiter(',');
  cmd->add_flag("--unit-error", o.unit_error, "1 m error amplitudes (harmonic 1 where the scene has none)");
  cmd->add_option("--damping", o.damping, "modal damping ratio (default the scene's)");
  cmd->add_option("--frequencies", o.frequencies, "frequencies: the lowest N flexible modes (default all)")
      ->check(count_at_least_one("the lowest N flexible modes; omit it for all"));
  cmd->add_option("--threads", o.threads, "worker threads (default all cores)")
      ->check(count_at_least_one("worker threads; omit it for all cores"));
  cmd->add_option("--csv", o.csv, "write the result table as CSV");
  cmd->add_option("--json", o.json, "write the result table, the timing and the kernel that ran as JSON");
  cmd->add_option("--svg,--plot", o.plot, "write PREFIX<measure>.svg: lines for 1-D, heat maps for 2-D (the prefix's folder is created)");
  cmd->add_flag("--timing", o.timing, "print the time spent per stage and how many points' modes came by rank-one updates");
  cmd->add_flag("--dense-modes", o.dense_modes,
                "solve every point's modes densely, not by rank-one updates (the same values; for comparisons)");
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

namespace {

/// A result column as an axis label with its unit: `power_total_w` → "power_total (W)"; per
/// unit error (1 m amplitudes) forces are per metre and powers per square metre.
std::string measure_label(const std::string& column, bool unit_error) {
  static const std::pair<const char*, const char*> units[] = {{"_w", "W"}, {"_n", "N"}, {"_hz", "Hz"}};
  for (const auto& [suffix, unit] : units) {
    const std::string sfx = suffix;
    if (column.size() > sfx.size() && column.compare(column.size() - sfx.size(), sfx.size(), sfx) == 0) {
      std::string u = unit;
      if (unit_error && u == "W") u = "W/m^2 of error";
      else if (unit_error && u == "N") u = "N/m of error";
      return column.substr(0, column.size() - sfx.size()) + " (" + u + ")";
    }
  }
  return column;
}

/// The plots of --plot: one line plot per measure and one of the frequencies for 1-D, one heat map
/// per measure for 2-D; returns how many files it wrote.
int write_sweep_plots(const SweepCommandOptions& o, const lumped::Scene& scene, const lumped::SweepOptions& s,
                       const lumped::SweepResult& r) {
  const int n_par = static_cast<int>(s.parameters.size());
  const std::string title = scene.title.empty() ? o.scene : scene.title;
  int files = 0;
  std::vector<std::string> axis;  // each parameter's path with its unit
  for (const auto& p : s.parameters) axis.push_back(lumped::axis_label(lumped::scene_key(scene, p.path)));
  if (n_par == 1) {
    const Eigen::VectorXd x = r.table.col(0);
    std::vector<io::Series> freq;
    for (int c = 1; c < static_cast<int>(r.columns.size()); ++c) {
      const std::string& name = r.columns[c];
      if (name[0] == 'f' && name.find("_hz") != std::string::npos) {
        // f3_hz: the third flexible mode, followed across the sweep
        const int k = std::stoi(name.substr(1, name.find("_hz") - 1));
        freq.push_back({"flexible mode " + std::to_string(k) + " (mode " + std::to_string(r.n_rigid + k) + ")", x, r.table.col(c)});
      } else {
        io::write_output(o.plot + name + ".svg",
                         io::line_plot_svg(title, axis[0], measure_label(name, o.unit_error), {{"", x, r.table.col(c)}}, true),
                         {o.scene});
        ++files;
      }
    }
    if (!freq.empty()) {
      io::write_output(o.plot + "frequencies.svg",
                       io::line_plot_svg(title + ": natural frequencies, each flexible mode followed by its shape", axis[0],
                                         "natural frequency (Hz)", freq, false), {o.scene});
      ++files;
    }
  } else {
    const auto& p0 = s.parameters[0].values;
    const auto& p1 = s.parameters[1].values;
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(p1.data(), static_cast<Eigen::Index>(p1.size()));
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(p0.data(), static_cast<Eigen::Index>(p0.size()));
    for (int c = 2; c < static_cast<int>(r.columns.size()); ++c) {
      Eigen::MatrixXd grid(y.size(), x.size());
      for (Eigen::Index i = 0; i < y.size(); ++i)
        for (Eigen::Index j = 0; j < x.size(); ++j) grid(i, j) = r.table(i * x.size() + j, c);
      io::write_output(o.plot + r.columns[c] + ".svg",
                       io::heat_map_svg(title, axis[1], axis[0], measure_label(r.columns[c], o.unit_error), x, y, grid),
                       {o.scene});
      ++files;
    }
  }
  return files;
}

}  // namespace

int run_sweep(const SweepCommandOptions& o) {
  // every output path before any work (the plots' names come from the measures; their folder is the prefix's)
  for (const std::string& out : {o.csv, o.json})
    if (!out.empty()) io::check_output_path(out, {o.scene});
  if (!o.plot.empty()) {
    std::vector<std::string> names;
    for (const auto& measure : o.measures) names.push_back(measure + ".svg");
    io::prepare_output_prefix(o.plot, names, {o.scene});
  }
  const lumped::Scene scene = load_scene(o.scene);
  lumped::SweepOptions s;
  try {
    for (const auto& set : o.sets) {
      const auto eq = set.find('=');
      if (eq == std::string::npos) throw std::invalid_argument(io::printable(set) + ": expected PATH=FROM:TO:STEP");
      s.parameters.push_back({set.substr(0, eq), lumped::parse_range(set.substr(eq + 1))});
    }
  } catch (const std::invalid_argument& e) {
    throw io::InputError(std::string("--set: ") + e.what());
  }
  std::tie(s.band_from, s.band_to) = band_of("--band", o.band, o.band_step);
  s.band_step = o.band_step;
  s.measures = o.measures;
  s.axis = o.axis == "mesh" ? lumped::Axis::mesh_frequency : lumped::Axis::excitation;
  s.excite = o.excite - 1;
  s.harmonics = o.harmonics;
  s.unit_error = o.unit_error;
  if (o.damping >= 0.0) s.damping = o.damping;
  s.n_frequencies = o.frequencies;
  s.threads = o.threads;
  s.rank_one_updates = !o.dense_modes;
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  auto progress = [&](long done, long total) {
    if (!bar) return;
    const int width = 40, filled = static_cast<int>(width * done / std::max(1L, total));
    std::fprintf(stderr, "\r[%s%s] %3d%% %ld/%ld points", std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), static_cast<int>(100 * done / std::max(1L, total)), done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
  lumped::SweepResult r;
  try {
    r = lumped::sweep(scene, s, progress);
  } catch (const io::InputError& e) {
    // The library names its options' fields; say which flag sets each.
    static const std::map<std::string, std::string> flag_of{{"SweepOptions::parameters", "--set"},
                                                            {"SweepOptions::measures", "--measure"},
                                                            {"SweepOptions::damping", "--damping"},
                                                            {"SweepOptions::unit_error", "--unit-error"}};
    throw flag_error(e, flag_of, o.scene);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(o.scene + ": " + e.what());
  }

  if (!o.csv.empty()) io::write_output(o.csv, io::matrix_table(r.columns, r.table).csv(), {o.scene});
  say_wrote("sweep", o.csv, o.quiet);
  if (!o.json.empty()) io::write_output(o.json, lumped::sweep_json(r, o.scene), {o.scene});
  say_wrote("sweep", o.json, o.quiet);
  if (!o.plot.empty()) {
    const int files = write_sweep_plots(o, scene, s, r);
    say_wrote("sweep", o.plot + "*.svg (" + std::to_string(files) + " files)", o.quiet);
  }
  const int n_par = static_cast<int>(s.parameters.size());
  if (!o.quiet) {
    std::printf("%ld points in %.2f s wall (response kernel %s); %d failed\n", static_cast<long>(r.table.rows()), r.wall_seconds,
                r.kernel.c_str(), r.n_failed);
    for (const lumped::MeshMode& m : r.not_reached)
      std::printf("  not reached: mode %d (%.1f Hz) of the scene as given holds %.0f %% of its strain energy in the meshes; "
                  "the band is %g to %g Hz\n",
                  m.mode + 1, m.hz, 100.0 * m.mesh_share, s.band_from, s.band_to);
    auto where = [&](Eigen::Index p) {
      std::string at;
      for (int k = 0; k < n_par; ++k) at += (k ? ", " : "") + r.columns[k] + " = " + io::format_number(r.table(p, k));
      return at;
    };
    if (std::find(r.columns.begin(), r.columns.end(), "f1_hz") != r.columns.end())
      std::printf("  f<k>_hz is flexible mode k: mode %d + k as gearvib modes numbers it (%d rigid-body modes)\n", r.n_rigid, r.n_rigid);
    for (std::size_t c = n_par; c < r.columns.size(); ++c) {
      Eigen::Index lo = 0, hi = 0;
      const Eigen::VectorXd col = r.table.col(static_cast<Eigen::Index>(c));
      if (col.hasNaN()) continue;
      const double min = col.minCoeff(&lo), max = col.maxCoeff(&hi);
      std::printf("  %-22s min %.5g at %s, max %.5g at %s\n", r.columns[c].c_str(), min, where(lo).c_str(), max,
                  where(hi).c_str());
    }
  }
  if (r.n_failed)  // the reason reaches stderr even with -q
    std::fprintf(stderr, "gearvib: error: %s: %d of %ld sweep points failed (their rows hold NaN); first: %s\n",
                 o.scene.c_str(), r.n_failed, static_cast<long>(r.table.rows()), r.first_failure.c_str());
  if (o.timing)
    std::printf("time per stage (thread-seconds): model %.3f, eigen-solve %.3f, response %.3f, reduction %.3f; "
                "modes of %ld of %ld points by rank-one updates\n",
                r.timing.model, r.timing.eigen, r.timing.response, r.timing.reduction, r.modal_updates,
                static_cast<long>(r.table.rows()));
  return r.n_failed ? kExitFailure : kExitSuccess;
}

}  // namespace gearvib::app
