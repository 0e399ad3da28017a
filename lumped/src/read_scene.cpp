#include "gearvib/lumped/read_scene.hpp"

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <toml++/toml.h>

#include "gearvib/core/format.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/effective.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

namespace {

using io::format_number;

constexpr std::uintmax_t kMaxSceneBytes = 4u << 20;  // a scene is a few kB; refuse the absurd



/// The TOML text of a value, shortened for a one-line message.
std::string value_text(const toml::node& node) {
  std::ostringstream out;
  if (const auto* s = node.as_string()) {
    out << '"' << printable(s->get()) << '"';
  } else if (const auto* d = node.as_floating_point()) {
    out << format_number(d->get());
  } else if (const auto* i = node.as_integer()) {
    out << i->get();
  } else if (const auto* b = node.as_boolean()) {
    out << (b->get() ? "true" : "false");
  } else if (node.is_table()) {
    out << "{...}";
  } else if (node.is_array()) {
    out << "[...]";
  } else if (const auto* d = node.as_date()) {
    out << *d;
  } else if (const auto* t = node.as_time()) {
    out << *t;
  } else if (const auto* dt = node.as_date_time()) {
    out << *dt;
  }
  std::string text = out.str();
  for (char& ch : text)
    if (ch == '\n' || ch == '\r') ch = ' ';
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

/// Reads one scene: type checks, unknown keys and required keys here; value rules in
/// lumped::first_validation_issue(). Remembers the line of every key for the messages.
class SceneReader {
 public:
  explicit SceneReader(std::string source) : source_(std::move(source)) {}

  /// `[fem]`; a relative mesh_file is resolved against the folder of the scene file.
  lumped::FemSettings fem(const toml::table& t) {
    allow(t, "fem", {"order", "element_size", "curvature_elements", "modes", "coupling_surface", "mesh_tie",
                     "patch_pitches", "hub_radius", "shaft_ends", "geometry", "corner_refinement", "mesh_file"});
    lumped::FemSettings f;
    f.order = optional_integer(t, "order", "fem").value_or(f.order);
    f.element_size = optional_number(t, "element_size", "fem");
    f.curvature_elements = optional_integer(t, "curvature_elements", "fem").value_or(f.curvature_elements);
    f.modes = optional_integer(t, "modes", "fem").value_or(f.modes);
    f.coupling_surface = optional_choice<lumped::CouplingSurface>(t, "coupling_surface", "fem").value_or(f.coupling_surface);
    f.mesh_tie = optional_choice<lumped::MeshTie>(t, "mesh_tie", "fem").value_or(f.mesh_tie);
    f.patch_pitches = optional_number(t, "patch_pitches", "fem").value_or(f.patch_pitches);
    f.hub_radius = optional_number(t, "hub_radius", "fem");
    f.shaft_ends = optional_choice<lumped::ShaftEnds>(t, "shaft_ends", "fem").value_or(f.shaft_ends);
    f.geometry = optional_choice<lumped::Geometry>(t, "geometry", "fem").value_or(f.geometry);
    f.corner_refinement = optional_number(t, "corner_refinement", "fem").value_or(f.corner_refinement);
    if (auto file = optional_string(t, "mesh_file", "fem")) {
      std::filesystem::path path(*file);
      if (!file->empty() && path.is_relative())
        path = std::filesystem::path(source_).parent_path() / path;
      f.mesh_file = file->empty() ? *file : path.lexically_normal().string();
    }
    return f;
  }

  /// `[calibration] stiffness_file`, resolved against the scene's folder, read and checked
  /// against the scene's coordinates and meshes.
  void calibration(const toml::table& t, lumped::Scene& scene) {
    allow(t, "calibration", {"stiffness_file"});
    std::string key;
    const auto* node = find(t, "stiffness_file", "calibration", key);
    const auto file = optional_string(t, "stiffness_file", "calibration");
    if (!file) fail_missing(t, "calibration", "stiffness_file", "an FE-calibrated stiffness file that compare wrote");
    std::filesystem::path path(*file);
    if (path.is_relative()) path = std::filesystem::path(source_).parent_path() / path;
    const std::string where = key + " = \"" + printable(*file) + "\"";
    lumped::Calibration c;
    try {
      c = lumped::read_calibration(path.lexically_normal().string());
    } catch (const InputError& e) {
      fail(line(*node), where + ": " + e.what());
    }
    const lumped::System springs = lumped::assemble_springs(lumped::make_gear_train(scene));
    if (c.coordinates.size() != springs.full_coordinates.size())
      fail(line(*node), where + ": it has " + std::to_string(c.coordinates.size()) + " coordinates, the scene " +
                            std::to_string(springs.full_coordinates.size()) + " (12n + 2): it was written for another scene");
    for (std::size_t k = 0; k < c.coordinates.size(); ++k)
      if (c.coordinates[k] != springs.full_coordinates[k].label)
        fail(line(*node), where + ": coordinate " + std::to_string(k + 1) + " is '" + printable(c.coordinates[k]) +
                              "', the scene's is '" + springs.full_coordinates[k].label + "'");
    const auto train = lumped::make_gear_train(scene);
    if (c.bodies.size() != train.bodies.size())
      fail(line(*node), where + ": " + std::to_string(c.bodies.size()) + " [[body]] tables for the scene's " +
                            std::to_string(train.bodies.size()) + " gear bodies");
    for (std::size_t b = 0; b < c.bodies.size(); ++b)
      if (c.bodies[b].name != train.bodies[b].name)
        fail(line(*node), where + ": body " + std::to_string(b + 1) + " is '" + printable(c.bodies[b].name) + "', the scene's is '" +
                              train.bodies[b].name + "'");
    scene.calibration = std::make_shared<const lumped::Calibration>(std::move(c));
  }

  /// `[effective]`: the lumped model's stiffness factors (effective.hpp), each key a stiffness of
  /// this scene and each factor in [1e-6, 1e6].
  void effective(const toml::table& t, lumped::Scene& scene) {
    allow(t, "effective", {"origin", "factors"});
    if (scene.calibration)
      fail(table_line(t, "effective"), "effective: a scene takes [calibration] or [effective], not both (the calibration "
                                       "replaces the stiffnesses the factors scale)");
    scene.effective.origin = optional_string(t, "origin", "effective").value_or("");
    const toml::table& factors = required_table(t, "factors", "effective");
    for (const auto& [key, node] : factors) {
      const std::string name(key.str());
      const std::string path = "effective.factors.\"" + printable(name) + "\"";
      try {
        (void)lumped::stiffness_key(scene, name);
      } catch (const std::invalid_argument& e) {
        fail(line(node), path + ": " + e.what());
      }
      const double v = to_number(node, path);
      if (!(v >= 1e-6 && v <= 1e6))
        fail(line(node), path + " = " + io::format_number(v) + ": a factor on the stiffness must lie in [1e-6, 1e6]");
      scene.effective.factors.emplace_back(name, v);
    }
  }

  lumped::Scene read(const toml::table& root, SceneContent content) {
    lumped::Scene scene;
    const bool transmission = root.contains("mesh") || root.contains("engine") ||
                              root.contains("load") || root.contains("countershaft");
    if (!transmission && content == SceneContent::transmission_or_material) {
      // A scene for the free elastic bodies of a mesh file: [material] and [fem] only.
      attempt([&] { allow(root, "", {"title", "material", "fem"}); });
      scene.material_only = true;
    } else {
      attempt([&] {
        allow(root, "", {"title", "material", "engine", "load", "mesh", "countershaft", "damping", "operating", "fem",
                         "calibration", "effective"});
      });
    }
    // Each table is read on its own, so that one run reports every table's error.
    attempt([&] {
      if (const auto* title = root.get("title")) {
        const auto* s = title->as_string();
        if (!s) fail_type(*title, "title", "must be a string");
        scene.title = s->get();
      }
    });
    attempt([&] { scene.material = material(required_table(root, "material", ""), "material"); });
    attempt([&] {
      if (const auto* t = optional_table(root, "fem", "")) scene.fem = fem(*t);
    });
    if (scene.material_only) {
      check(scene);
      return scene;
    }
    attempt([&] { scene.engine = rotor(required_table(root, "engine", ""), "engine"); });
    attempt([&] { scene.load = rotor(required_table(root, "load", ""), "load"); });

    std::vector<const toml::table*> meshes, shafts;
    attempt([&] { meshes = array_of_tables(root, "mesh", "", /*required=*/true); });
    // A mesh takes its rotation from the one before; after a mesh that failed to read, a stand-in
    // (the scene is refused anyway), so that its error is not reported again as the next one's.
    std::optional<lumped::Rotation> previous;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const std::size_t read = scene.meshes.size();
      attempt([&] { scene.meshes.push_back(mesh(*meshes[i], indexed("mesh", i), previous)); });
      previous = scene.meshes.size() > read ? scene.meshes.back().rotation : lumped::Rotation::cw;
    }
    attempt([&] { shafts = array_of_tables(root, "countershaft", "", /*required=*/false); });
    for (std::size_t i = 0; i < shafts.size(); ++i)
      attempt([&] { scene.countershafts.push_back(countershaft(*shafts[i], indexed("countershaft", i))); });

    attempt([&] {
      if (const auto* t = optional_table(root, "damping", "")) {
        allow(*t, "damping", {"modal_ratio"});
        scene.modal_ratio = required_number(*t, "modal_ratio", "damping", "modal damping ratio");
      }
    });
    attempt([&] {
      if (const auto* t = optional_table(root, "operating", "")) {
        allow(*t, "operating", {"input_speed_rpm"});
        scene.input_speed_rpm = required_number(*t, "input_speed_rpm", "operating", "pinion-1 shaft speed, rpm");
      }
    });
    check(scene);
    for (const auto& issue : lumped::plausibility_issues(scene)) {
      const int at = line_of(issue.key_path);
      scene.warnings.push_back(source_ + (at > 0 ? ":" + std::to_string(at) : std::string()) + ": " + issue.sentence);
    }
    if (const auto* t = optional_table(root, "calibration", "")) calibration(*t, scene);
    if (const auto* t = optional_table(root, "effective", "")) effective(*t, scene);
    return scene;
  }

 private:
  std::string source_;
  std::map<std::string, int> lines_;  // key path → line in the file
  std::vector<std::string> errors_;   // every table's error so far, "FILE:LINE: sentence"
  std::string first_key_;             // the first error's key path
  static constexpr std::size_t kMaxErrors = 20;

  /// Runs `read`, keeping its error (if any) for check() instead of stopping.
  template <typename Read>
  void attempt(const Read& read) {
    try {
      read();
    } catch (const InputError& e) {
      if (errors_.empty()) first_key_ = e.key_path();
      errors_.push_back(e.what());
    }
  }
  /// Throws InputError with every error found: the tables' own (a missing key, a wrong type,
  /// an unknown key), else every rule of lumped::validation_issues(); one line each.
  void check(const lumped::Scene& scene) {
    if (errors_.empty())
      for (const auto& issue : lumped::validation_issues(scene)) {
        const int at = line_of(issue.key_path);
        if (errors_.empty()) first_key_ = issue.key_path;
        errors_.push_back(source_ + (at > 0 ? ":" + std::to_string(at) : std::string()) + ": " + issue.sentence);
      }
    if (errors_.empty()) return;
    std::string text;
    for (std::size_t k = 0; k < std::min(errors_.size(), kMaxErrors); ++k) text += (k ? "\n" : "") + errors_[k];
    if (errors_.size() > kMaxErrors)
      text += "\n" + source_ + ": and " + std::to_string(errors_.size() - kMaxErrors) + " more errors";
    throw InputError(text, first_key_);
  }

  [[noreturn]] void fail(int line, const std::string& sentence) const {
    std::string where = source_;
    if (line > 0) where += ":" + std::to_string(line);
    throw InputError(where + ": " + sentence);
  }
  [[noreturn]] void fail_type(const toml::node& node, const std::string& path,
                              const std::string& rule) const {
    fail(line(node), path + " = " + value_text(node) + ": " + rule + " (found " + type_name(node) + ")");
  }

  static int line(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

  static std::string join(const std::string& parent, std::string_view key) {
    return parent.empty() ? std::string(key) : parent + "." + std::string(key);
  }
  /// The header that opens the table at `path` in a TOML file: `[engine]`, and for a table in
  /// an element of an array of tables, `mesh[1].gear`, the header `[mesh.gear]` that follows
  /// that element's `[[mesh]]` (TOML names the element by its place, not by an index).
  static std::string toml_header(const std::string& path) {
    std::string header, owner;
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (path[i] != '[') {
        header += path[i];
        continue;
      }
      const std::size_t close = path.find(']', i);
      if (owner.empty()) owner = "the " + ordinal(path.substr(i + 1, close - i - 1)) + " [[" + header + "]]";
      i = close;
    }
    return "[" + header + "]" + (owner.empty() ? "" : ", after " + owner);
  }
  static std::string ordinal(const std::string& number) {
    const int n = std::atoi(number.c_str());
    const int last = n % 10, tens = n % 100;
    const char* suffix = (tens >= 11 && tens <= 13) ? "th" : last == 1 ? "st" : last == 2 ? "nd" : last == 3 ? "rd" : "th";
    return number + suffix;
  }
  static std::string indexed(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i + 1) + "]";
  }

  void remember(const std::string& path, const toml::node& node) { lines_[path] = line(node); }

  /// The node of `key` in `t` (null when absent), its key path in `key_path`, its line remembered.
  const toml::node* find(const toml::table& t, std::string_view key, const std::string& path,
                         std::string& key_path) {
    key_path = join(path, key);
    const auto* node = t.get(key);
    if (node) remember(key_path, *node);
    return node;
  }

  /// The line of a key path, or of its nearest enclosing key that was read.
  int line_of(std::string path) const {
    while (!path.empty()) {
      if (const auto it = lines_.find(path); it != lines_.end()) return it->second;
      const auto cut = path.find_last_of(".[");
      if (cut == std::string::npos) break;
      path.resize(cut);
    }
    return 0;
  }

  void allow(const toml::table& table, const std::string& path,
             std::initializer_list<std::string_view> keys) {
    for (const auto& [key, node] : table) {
      const std::string_view name = key.str();
      if (std::find(keys.begin(), keys.end(), name) != keys.end()) continue;
      std::string sentence = join(path, printable(name)) + ": unknown key" +
                             did_you_mean(name, std::vector<std::string>(keys.begin(), keys.end()));
      sentence += "; ";
      sentence += path.empty() ? "the top level" : path;
      sentence += " takes:";
      for (const auto candidate : keys) sentence += " " + std::string(candidate);
      fail(line(node), sentence);
    }
  }

  int table_line(const toml::table& table, const std::string& path) const {
    const int l = static_cast<int>(table.source().begin.line);
    return l > 0 ? l : line_of(path);
  }

  [[noreturn]] void fail_missing(const toml::table& table, const std::string& path,
                                 std::string_view key, const std::string& meaning) const {
    // A key missing at the top level has no line of its own to point at.
    fail(path.empty() ? 0 : table_line(table, path),
         join(path, key) + ": required key is missing (" + meaning + ")");
  }

  const toml::table* optional_table(const toml::table& parent, std::string_view key,
                                    const std::string& path) {
    std::string p;
    const auto* node = find(parent, key, path, p);
    if (!node) return nullptr;
    const auto* table = node->as_table();
    if (!table) fail_type(*node, p, "must be a table");
    return table;
  }

  const toml::table& required_table(const toml::table& parent, std::string_view key,
                                    const std::string& path) {
    const auto* table = optional_table(parent, key, path);
    if (!table) fail_missing(parent, path, key, "a table " + toml_header(join(path, key)));
    return *table;
  }

  std::vector<const toml::table*> array_of_tables(const toml::table& parent, std::string_view key,
                                                  const std::string& path, bool required) {
    std::vector<const toml::table*> tables;
    std::string p;
    const auto* node = find(parent, key, path, p);
    if (!node) {
      if (required) fail_missing(parent, path, key, "at least one [[" + p + "]] table");
      return tables;
    }
    const auto* array = node->as_array();
    if (!array) fail_type(*node, p, "must be an array of tables, written [[" + p + "]]");
    constexpr std::size_t kMaxEntries = 10000;
    if (array->size() > kMaxEntries)
      fail(line(*node), p + ": " + std::to_string(array->size()) + " entries: at most " +
                            std::to_string(kMaxEntries) + " are accepted");
    for (std::size_t i = 0; i < array->size(); ++i) {
      const auto& element = *array->get(i);
      remember(indexed(p, i), element);
      const auto* table = element.as_table();
      if (!table) fail_type(element, indexed(p, i), "must be a table");
      tables.push_back(table);
    }
    return tables;
  }

  double to_number(const toml::node& node, const std::string& path) {
    remember(path, node);
    if (const auto* d = node.as_floating_point()) return d->get();
    if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
    fail_type(node, path, "must be a number");
  }

  std::optional<double> optional_number(const toml::table& t, std::string_view key,
                                        const std::string& path) {
    const auto* node = t.get(key);
    if (!node) return std::nullopt;
    return to_number(*node, join(path, key));
  }

  double required_number(const toml::table& t, std::string_view key, const std::string& path,
                         const std::string& meaning) {
    const auto value = optional_number(t, key, path);
    if (!value) fail_missing(t, path, key, meaning);
    return *value;
  }

  std::optional<int> optional_integer(const toml::table& t, std::string_view key,
                                      const std::string& path) {
    std::string p;
    const auto* node = find(t, key, path, p);
    if (!node) return std::nullopt;
    const auto* i = node->as_integer();
    if (!i) fail_type(*node, p, "must be an integer");
    const std::int64_t v = i->get();
    if (v < INT_MIN || v > INT_MAX) fail(line(*node), p + " = " + std::to_string(v) + ": out of range");
    return static_cast<int>(v);
  }

  std::optional<std::string> optional_string(const toml::table& t, std::string_view key,
                                             const std::string& path) {
    std::string p;
    const auto* node = find(t, key, path, p);
    if (!node) return std::nullopt;
    const auto* s = node->as_string();
    if (!s) fail_type(*node, p, "must be a string");
    return s->get();
  }

  /// A string key that must name a value of `Enum` (lumped::EnumNames), as that value.
  template <typename Enum>
  std::optional<Enum> optional_choice(const toml::table& t, std::string_view key, const std::string& path) {
    const auto text = optional_string(t, key, path);
    if (!text) return std::nullopt;
    std::string names;
    for (const auto& [name, value] : lumped::EnumNames<Enum>::values) {
      if (*text == name) return value;
      names += names.empty() ? "" : " or ";
      names += "\"" + std::string(name) + "\"";
    }
    const std::string p = join(path, key);
    fail(line_of(p), p + " = \"" + printable(*text) + "\": must be " + names);
  }

  template <std::size_t N>
  std::optional<std::array<double, N>> optional_numbers(const toml::table& t, std::string_view key,
                                                        const std::string& path,
                                                        const std::string& meaning) {
    std::string p;
    const auto* node = find(t, key, path, p);
    if (!node) return std::nullopt;
    const auto* array = node->as_array();
    if (!array || array->size() != N)
      fail(line(*node), p + " = " + value_text(*node) + ": must be an array of " +
                            std::to_string(N) + " numbers " + meaning);
    std::array<double, N> values{};
    for (std::size_t k = 0; k < N; ++k) values[k] = to_number(*array->get(k), indexed(p, k));
    return values;
  }

  lumped::Material material(const toml::table& t, const std::string& path) {
    allow(t, path, {"youngs_modulus", "poisson_ratio", "density"});
    lumped::Material m;
    m.youngs_modulus = required_number(t, "youngs_modulus", path, "Young's modulus, Pa");
    m.poisson_ratio = required_number(t, "poisson_ratio", path, "Poisson's ratio");
    m.density = required_number(t, "density", path, "density, kg/m^3");
    return m;
  }

  lumped::Rotor rotor(const toml::table& t, const std::string& path) {
    allow(t, path, {"inertia", "torsional_stiffness"});
    lumped::Rotor r;
    r.inertia = required_number(t, "inertia", path, "torsional inertia, kg m^2");
    r.torsional_stiffness =
        required_number(t, "torsional_stiffness", path, "torsional stiffness, N m/rad");
    return r;
  }

  lumped::GearBody body(const toml::table& t, const std::string& path) {
    allow(t, path, {"teeth", "pitch_radius", "face_width", "outer_radius", "bore_radius", "mass",
                    "inertia", "material", "bearing"});
    lumped::GearBody b;
    const auto teeth = optional_integer(t, "teeth", path);
    if (!teeth) fail_missing(t, path, "teeth", "number of teeth");
    b.teeth = *teeth;
    b.pitch_radius = required_number(t, "pitch_radius", path, "pitch radius, m");
    b.face_width = required_number(t, "face_width", path, "face width, m");
    b.outer_radius = optional_number(t, "outer_radius", path);
    b.bore_radius = optional_number(t, "bore_radius", path);
    b.mass = optional_number(t, "mass", path);
    b.inertia = optional_numbers<3>(t, "inertia", path, "[I_x, I_y, I_z] in kg m^2");
    if (const auto* m = optional_table(t, "material", path))
      b.material = material(*m, join(path, "material"));
    if (const auto* bt = optional_table(t, "bearing", path)) {
      const std::string p = join(path, "bearing");
      allow(*bt, p, {"x", "y", "z", "tilt"});
      b.bearing.x = optional_number(*bt, "x", p).value_or(0.0);
      b.bearing.y = optional_number(*bt, "y", p).value_or(0.0);
      b.bearing.z = optional_number(*bt, "z", p).value_or(0.0);
      if (const auto tilt = optional_numbers<2>(*bt, "tilt", p, "[k_theta_y, k_theta_z] in N m/rad"))
        b.bearing.tilt = *tilt;
    }
    return b;
  }

  lumped::GearPair mesh(const toml::table& t, const std::string& path,
                    std::optional<lumped::Rotation> previous) {
    allow(t, path, {"rotation", "position_angle", "pressure_angle", "helix_angle", "stiffness",
                    "pinion", "gear", "transmission_error"});
    lumped::GearPair m;
    if (const auto rotation = optional_choice<lumped::Rotation>(t, "rotation", path)) {
      m.rotation = *rotation;
    } else if (previous) {
      // External gears: pinion i+1 turns with gear i, opposite to pinion i.
      m.rotation = *previous == lumped::Rotation::cw ? lumped::Rotation::ccw : lumped::Rotation::cw;
    } else {
      fail_missing(t, path, "rotation", "\"cw\" or \"ccw\", the pinion's mean rotation; required on mesh 1");
    }
    m.position_angle = optional_number(t, "position_angle", path).value_or(0.0);
    m.pressure_angle = required_number(t, "pressure_angle", path, "normal pressure angle, degrees");
    m.helix_angle = optional_number(t, "helix_angle", path).value_or(0.0);
    m.stiffness = required_number(t, "stiffness", path, "mean mesh stiffness, N/m");
    m.pinion = body(required_table(t, "pinion", path), join(path, "pinion"));
    m.gear = body(required_table(t, "gear", path), join(path, "gear"));
    const auto errors = array_of_tables(t, "transmission_error", path, /*required=*/false);
    for (std::size_t k = 0; k < errors.size(); ++k) {
      const std::string p = indexed(join(path, "transmission_error"), k);
      const auto& e = *errors[k];
      allow(e, p, {"harmonic", "amplitude", "phase"});
      lumped::TransmissionErrorHarmonic h;
      const auto harmonic = optional_integer(e, "harmonic", p);
      if (!harmonic) fail_missing(e, p, "harmonic", "k, the multiple of the mesh frequency");
      h.harmonic = *harmonic;
      h.amplitude = required_number(e, "amplitude", p, "peak transmission error, m");
      h.phase = optional_number(e, "phase", p).value_or(0.0);
      m.transmission_error.push_back(h);
    }
    return m;
  }

  lumped::Countershaft countershaft(const toml::table& t, const std::string& path) {
    allow(t, path, {"length", "diameter", "bore_diameter", "model", "material", "elements"});
    lumped::Countershaft s;
    s.length = required_number(t, "length", path, "gear-to-pinion centre distance along X, m");
    s.diameter = required_number(t, "diameter", path, "outer diameter, m");
    s.bore_diameter = optional_number(t, "bore_diameter", path).value_or(0.0);
    const auto model = optional_choice<lumped::ShaftModel>(t, "model", path);
    if (!model) fail_missing(t, path, "model", "\"timoshenko\" or \"rigid\"");
    s.model = *model;
    if (const auto* m = optional_table(t, "material", path))
      s.material = material(*m, join(path, "material"));
    s.elements = optional_integer(t, "elements", path).value_or(1);
    return s;
  }
};

}  // namespace

lumped::Scene parse_scene(std::string_view text, const std::string& source_name,
                          SceneContent content) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    std::string where = source_name;
    if (begin.line > 0) where += ":" + std::to_string(begin.line);
    std::string what(e.description());
    for (char& ch : what)
      if (ch == '\n' || ch == '\r') ch = ' ';
    throw InputError(where + ": not valid TOML: " + what);
  }
  return SceneReader(source_name).read(root, content);
}

lumped::Scene read_scene(const std::string& path, SceneContent content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path + ": cannot read the scene: no such file");
  if (fs::is_directory(status)) throw InputError(path + ": cannot read the scene: it is a directory");
  if (!fs::is_regular_file(status))
    throw InputError(path + ": cannot read the scene: not a regular file");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > kMaxSceneBytes)
    throw InputError(path + ": cannot read the scene: " + std::to_string(size) +
                     " bytes, more than the " + std::to_string(kMaxSceneBytes) +
                     " that a scene may have");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the scene: permission denied or unreadable");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(path + ": the scene is empty");
  return parse_scene(text, path, content);
}

}  // namespace gearvib::io
