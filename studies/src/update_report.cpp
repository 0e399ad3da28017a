#include "gearvib/studies/update_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gearvib/core/document.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/compare_report.hpp"

namespace gearvib::studies {

namespace {

using io::format;

bool is_header(const std::string& line, std::string* name) {
  const auto start = line.find_first_not_of(" \t");
  if (start == std::string::npos || line[start] != '[') return false;
  const auto open = line.find_first_not_of("[ \t", start);
  const auto close = line.find(']', start);
  if (open == std::string::npos || close == std::string::npos || close < open) return false;
  std::string n = line.substr(open, close - open);
  while (!n.empty() && (n.back() == ' ' || n.back() == '\t')) n.pop_back();
  *name = n;
  return true;
}

/// "gear1 tilt[1]", "mesh1 k_m", "countershaft1 EI": a parameter's short name for a chart.
std::string short_name(const lumped::StiffnessKey& key) {
  using Kind = lumped::StiffnessKey::Kind;
  static const char* kDirection[5] = {"x", "y", "z", "tilt[1]", "tilt[2]"};
  const std::string i = std::to_string(key.index / (key.kind == Kind::bearing ? 2 : 1) + 1);
  switch (key.kind) {
    case Kind::mesh: return "mesh" + i + " k_m";
    case Kind::bearing: return (key.index % 2 ? "gear" : "pinion") + i + " " + kDirection[key.direction];
    case Kind::shaft_axial: return "countershaft" + i + " EA";
    case Kind::shaft_torsion: return "countershaft" + i + " GJ";
    case Kind::shaft_bending: return "countershaft" + i + " EI";
    case Kind::engine: return "engine k";
    case Kind::load: return "load k";
  }
  return key.path;
}

std::string regressed_sentence(const UpdateRun& run) {
  std::string modes;
  for (int m : run.regressed) modes += (modes.empty() ? "" : ", ") + std::to_string(m);
  return "the updated model no longer passes against FE mode" + std::string(run.regressed.size() > 1 ? "s " : " ") + modes +
         ", which the scene passed: use the scene, or fit fewer parameters (--parameters) or modes (--weight MODE=0)";
}

int passed(const compare::Correlation& c) {
  int count = 0;
  for (const auto& p : c.pairs) count += p.pass;
  return count;
}

nlohmann::ordered_json verdict_json(const compare::Correlation& c) {
  return {{"pass", c.pass}, {"passed", passed(c)}, {"judged", c.pairs.size()}, {"summary", c.summary}};
}

io::Table parameter_table(const UpdateRun& run, bool raw) {
  io::Table t;
  t.header = {"key", "before", "after", "after / before", "factor written", "sensitivity", "fate"};
  for (const auto& p : run.update.parameters) {
    const auto num = [&](double v) { return raw ? format("%.17g", v) : format("%.5g", v); };
    t.rows.push_back({p.key.path, num(p.before), num(p.after), raw ? format("%.17g", p.after / p.before) : format("%.4f", p.after / p.before),
                      num(p.factor), num(p.sensitivity), to_string(p.fate)});
    if (p.before == 0.0) t.rows.back()[3] = "";
    t.highlight.push_back(p.fate == UpdatedParameter::Fate::on_lower_bound || p.fate == UpdatedParameter::Fate::on_upper_bound);
  }
  return t;
}

io::Table mode_table(const UpdateRun& run, bool raw) {
  io::Table t;
  t.header = {"FE mode", "FE (Hz)", "weight", "lumped before", "before (Hz)", "delta f before", "MAC before",
              "lumped after", "after (Hz)", "delta f after", "MAC after"};
  for (const auto& m : run.update.modes) {
    const auto hz = [&](double v) { return raw ? format("%.17g", v) : format("%.2f", v); };
    const auto delta = [&](int mode, double f) { return mode ? (raw ? format("%.17g", (f - m.fe_hz) / m.fe_hz) : io::percent((f - m.fe_hz) / m.fe_hz, 2)) : ""; };
    const auto mode = [](int k) { return k ? std::to_string(k) : std::string("-"); };
    t.rows.push_back({std::to_string(m.fe_mode), hz(m.fe_hz), io::format_number(m.weight), mode(m.lumped_before),
                      m.lumped_before ? hz(m.before_hz) : "", delta(m.lumped_before, m.before_hz),
                      m.lumped_before ? format("%.4f", m.mac_before) : "", mode(m.lumped_after), m.lumped_after ? hz(m.after_hz) : "",
                      delta(m.lumped_after, m.after_hz), m.lumped_after ? format("%.4f", m.mac_after) : ""});
  }
  return t;
}

std::string parameters_svg(const UpdateRun& run) {
  std::vector<std::string> labels;
  std::vector<double> change;
  std::vector<bool> bound;
  for (const auto& p : run.update.parameters) {
    if (p.fate == UpdatedParameter::Fate::zero || p.fate == UpdatedParameter::Fate::unseen) continue;
    labels.push_back(short_name(p.key));
    change.push_back(std::log10(p.after / p.before));
    bound.push_back(p.fate != UpdatedParameter::Fate::fitted);
  }
  if (labels.empty()) return "";
  return io::bar_chart_svg("The fitted stiffnesses, log10(after / before) (red: on a bound)", "log10(after / before)", labels,
                           Eigen::Map<const Eigen::VectorXd>(change.data(), static_cast<Eigen::Index>(change.size())), {0.0}, bound);
}

std::string delta_svg(const compare::Correlation& c, int n_rigid, double tolerance, const std::string& title) {
  std::vector<std::string> labels;
  std::vector<double> delta;
  std::vector<bool> failed;
  for (const auto& p : c.pairs) {
    labels.push_back("L" + std::to_string(p.lumped + n_rigid + 1) + " (" + format("%.0f", p.lumped_hz) + " Hz)");
    delta.push_back(p.fe >= 0 ? 100.0 * p.delta : NAN);
    failed.push_back(!p.pass);
  }
  if (labels.empty()) return "";
  return io::bar_chart_svg(title, "delta f (%)", labels,
                           Eigen::Map<const Eigen::VectorXd>(delta.data(), static_cast<Eigen::Index>(delta.size())),
                           delta_chart_options(tolerance, failed));
}

}  // namespace

std::string updated_scene_text(const std::string& original, const lumped::Effective& effective, const std::string& scene_dir,
                               const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::istringstream in(original);
  std::string line, out, name, table;
  bool skipping = false;
  const std::string ours = lumped::effective_table({});
  while (std::getline(in, line)) {
    if (is_header(line, &name)) {
      table = name;
      skipping = name == "effective" || name.rfind("effective.", 0) == 0;
    }
    if (skipping) continue;
    if (!line.empty() && line[0] == '#' && ours.find(line + "\n") != std::string::npos) continue;  // our own comment
    const auto key = line.find_first_not_of(" \t");
    if (table == "fem" && key != std::string::npos && line.compare(key, 9, "mesh_file") == 0) {
      const auto eq = line.find('=');
      const auto q1 = line.find('"', eq), q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
      if (eq != std::string::npos && q1 != std::string::npos && q2 != std::string::npos) {
        const fs::path file(line.substr(q1 + 1, q2 - q1 - 1));
        if (file.is_relative() && !file.empty()) {
          const fs::path moved = fs::absolute(fs::path(scene_dir) / file).lexically_normal().lexically_relative(fs::absolute(out_dir).lexically_normal());
          line = line.substr(0, key) + "mesh_file = " + io::toml_quote(moved.string()) + "  # relative to this file (gearvib update)";
        }
      }
    }
    out += line + "\n";
  }
  while (out.size() >= 2 && out[out.size() - 1] == '\n' && out[out.size() - 2] == '\n') out.pop_back();
  if (!effective.empty()) out += "\n" + lumped::effective_table(effective);
  return out;
}

std::string update_json(const UpdateRun& run, const std::string& updated_path) {
  const Update& u = run.update;
  nlohmann::ordered_json j;
  j["scene"] = run.before.scene_path;
  j["updated_scene"] = updated_path;
  j["status"] = to_string(u.status);
  j["message"] = u.message;
  j["pass_before"] = run.before.correlation.pass;
  j["pass_after"] = run.after.pass;
  j["regressed_fe_modes"] = run.regressed;
  auto parameters = nlohmann::ordered_json::array();
  for (const auto& p : u.parameters)
    parameters.push_back({{"key", p.key.path}, {"before", p.before}, {"after", p.after},
                          {"ratio", p.before != 0.0 ? nlohmann::ordered_json(p.after / p.before) : nlohmann::ordered_json(nullptr)},
                          {"factor", p.factor}, {"sensitivity", p.sensitivity}, {"fate", to_string(p.fate)}});
  j["parameters"] = parameters;
  j["singular_values"] = std::vector<double>(u.singular_values.data(), u.singular_values.data() + u.singular_values.size());
  auto iterations = nlohmann::ordered_json::array();
  for (const auto& it : u.iterations)
    iterations.push_back({{"round", it.round}, {"cost", it.cost}, {"rms", it.rms}, {"damping", it.damping}, {"modes", it.modes}});
  j["iterations"] = iterations;
  auto modes = nlohmann::ordered_json::array();
  for (const auto& m : u.modes) {
    const auto delta = [&](int mode, double f) { return mode ? nlohmann::ordered_json((f - m.fe_hz) / m.fe_hz) : nlohmann::ordered_json(nullptr); };
    modes.push_back({{"fe_mode", m.fe_mode}, {"fe_hz", m.fe_hz}, {"weight", m.weight},
                     {"lumped_before", m.lumped_before}, {"before_hz", m.before_hz}, {"delta_before", delta(m.lumped_before, m.before_hz)},
                     {"mac_before", m.mac_before}, {"lumped_after", m.lumped_after}, {"after_hz", m.after_hz},
                     {"delta_after", delta(m.lumped_after, m.after_hz)}, {"mac_after", m.mac_after}});
  }
  j["modes"] = modes;
  j["verdict"] = {{"before", verdict_json(run.before.correlation)}, {"after", verdict_json(run.after)}};
  j["cost"] = {{"fe_seconds", run.before.fe_seconds}, {"fit_seconds", u.seconds}, {"verdict_seconds", run.verdict_seconds},
               {"lumped_solves", u.solves},
               {"fraction_of_fe", run.before.fe_seconds > 0.0 ? (u.seconds + run.verdict_seconds) / run.before.fe_seconds : 0.0}};
  return j.dump(2) + "\n";
}

std::string update_table(const UpdateRun& run) {
  std::ostringstream s;
  for (const auto& p : run.update.parameters)
    if (p.fate != UpdatedParameter::Fate::zero && std::abs(p.after / p.before - 1.0) >= 1e-4)
      s << "parameter: " << p.key.path << ": " << io::format_number(p.before) << " -> " << io::format_number(p.after) << " (x"
        << format("%.4f", p.after / p.before) << ", " << to_string(p.fate) << ")\n";
  for (const auto& p : run.update.parameters)
    if (p.fate == UpdatedParameter::Fate::unseen) s << "kept: " << p.key.path << " (not seen by the modes used)\n";
  s << "fit: " << to_string(run.update.status) << (run.update.message.empty() ? "" : ": " + run.update.message) << "; "
    << run.update.iterations.size() << " steps, " << run.update.solves << " lumped solves, " << format("%.3f s", run.update.seconds)
    << "; " << run.update.modes.size() << " FE modes used\n";
  s << "before: " << (run.before.correlation.pass ? "PASS: " : "FAIL: ") << run.before.correlation.summary << "\n";
  if (!run.regressed.empty()) s << "warning: " << regressed_sentence(run) << "\n";
  return s.str();
}

std::vector<std::string> update_files() {
  return {"updated.toml", "update.json", "update.md", "update.html", "parameters.svg", "delta_f.svg", "parameters.csv", "modes.csv"};
}

void write_update_report(const UpdateRun& run, const std::string& dir, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  const auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  const double tol = run.before.options.tolerance;
  const int n_rigid = run.before.lumped.n_rigid;
  const std::string params = parameters_svg(run);
  const std::string delta = io::stack_svg({delta_svg(run.before.correlation, n_rigid, tol, "Before: (lumped - FE) / FE, red fails, x no partner"),
                                           delta_svg(run.after, run.update.lumped.n_rigid, tol, "After: (lumped - FE) / FE, red fails, x no partner")});
  io::write_output(path("parameters.svg"), params, inputs);
  io::write_output(path("delta_f.svg"), delta, inputs);
  io::write_output(path("parameters.csv"), parameter_table(run, true).csv(), inputs);
  io::write_output(path("modes.csv"), mode_table(run, true).csv(), inputs);
  using Tone = io::Document::Tone;
  io::Document doc("gearvib update: " + (run.before.scene.title.empty() ? run.before.scene_path : run.before.scene.title));
  doc.paragraph(std::string(run.after.pass ? "PASS" : "FAIL") + " after the update: " + run.after.summary, run.after.pass ? Tone::pass : Tone::fail);
  if (!run.regressed.empty()) doc.paragraph("Warning: " + regressed_sentence(run) + ".", Tone::fail);
  doc.paragraph(std::string("Before: ") + (run.before.correlation.pass ? "PASS: " : "FAIL: ") + run.before.correlation.summary);
  doc.paragraph("The fit: " + std::string(to_string(run.update.status)) + (run.update.message.empty() ? "" : " (" + run.update.message + ")") +
                ", " + std::to_string(run.update.iterations.size()) + " steps, " + std::to_string(run.update.solves) +
                " lumped solves, " + format("%.3f s", run.update.seconds) + " against the FE solve's " +
                format("%.1f s", run.before.fe_seconds) + ". The updated scene is updated.toml: its [effective] factors act on the "
                "lumped model only; gearvib compare updated.toml checks it afresh.");
  doc.heading(2, "The parameters");
  doc.figure("parameters.svg", "each fitted stiffness, after / before on a log scale", params);
  doc.table(parameter_table(run, false));
  std::string sv;
  for (Eigen::Index k = 0; k < run.update.singular_values.size(); ++k) sv += (k ? ", " : "") + format("%.3g", run.update.singular_values(k));
  doc.paragraph("Singular values of the weighted sensitivity matrix (relative frequency per unit ln factor): " + (sv.empty() ? "none" : sv) + ".");
  doc.heading(2, "The modes");
  doc.figure("delta_f.svg", "each lumped mode's delta f against its FE partner, before and after", delta);
  doc.table(mode_table(run, false));
  doc.files(update_files());
  io::write_output(path("update.md"), doc.markdown(), inputs);
  io::write_output(path("update.html"), doc.html(report_style()), inputs);
}

std::string write_update(const UpdateRun& run, const std::string& dir, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::string updated;
  if (run.update.status != Status::failed) {
    const std::string& source = run.before.scene_path;
    std::ifstream in(source, std::ios::binary);
    if (!in) throw io::InputError(source + ": cannot read the scene file, whose text the updated scene keeps");
    std::stringstream text;
    text << in.rdbuf();
    updated = (fs::path(dir) / "updated.toml").string();
    io::write_output(updated, updated_scene_text(text.str(), run.update.effective, fs::path(source).parent_path().string(), dir), inputs);
    using Factors = std::map<std::string, double>;
    const auto& fitted = run.update.effective.factors;
    const lumped::Scene back = io::read_scene(updated);
    if (Factors(back.effective.factors.begin(), back.effective.factors.end()) != Factors(fitted.begin(), fitted.end()))
      throw io::InputError(updated + ": the written scene does not read back with the fitted [effective] factors");
  }
  io::write_output((fs::path(dir) / "update.json").string(), update_json(run, updated), inputs);
  write_update_report(run, dir, inputs);
  return updated;
}

}  // namespace gearvib::studies
