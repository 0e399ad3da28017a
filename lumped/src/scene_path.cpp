#include "gearvib/lumped/scene_path.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "gearvib/core/format.hpp"

namespace gearvib::lumped {

using io::format_number;

namespace {

/// `mesh[3].pinion.inertia[2]` → {("mesh", 3), ("pinion", 0), ("inertia", 2)} (0 = no index).
std::vector<std::pair<std::string, int>> tokens(const std::string& path) {
  std::vector<std::pair<std::string, int>> out;
  std::size_t i = 0;
  while (i < path.size()) {
    std::size_t end = path.find_first_of(".[", i);
    std::string name = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    int index = 0;
    i = end == std::string::npos ? path.size() : end;
    if (i < path.size() && path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) throw std::invalid_argument(path + ": unclosed '['");
      try {
        index = std::stoi(path.substr(i + 1, close - i - 1));
      } catch (const std::exception&) {
        throw std::invalid_argument(path + ": the index must be a number");
      }
      if (index < 1) throw std::invalid_argument(path + ": indices start at 1");
      i = close + 1;
    }
    if (name.empty()) throw std::invalid_argument(path + ": empty key");
    out.emplace_back(name, index);
    if (i < path.size() && path[i] == '.') ++i;
  }
  return out;
}

int to_integer(const std::string& path, double v) {
  if (std::abs(v - std::round(v)) > 1e-9 || std::abs(v) > 1e9)
    throw std::invalid_argument(path + " = " + format_number(v) + ": must be an integer");
  return static_cast<int>(std::lround(v));
}

using Setter = std::function<void(Scene&, double)>;

Setter material_key(const std::string& path, const std::string& key,
                    std::function<Material&(Scene&)> get_or_create) {
  if (key == "youngs_modulus") return [get_or_create](Scene& s, double v) { get_or_create(s).youngs_modulus = v; };
  if (key == "poisson_ratio") return [get_or_create](Scene& s, double v) { get_or_create(s).poisson_ratio = v; };
  if (key == "density") return [get_or_create](Scene& s, double v) { get_or_create(s).density = v; };
  throw std::invalid_argument(path + ": no such material key (youngs_modulus, poisson_ratio, density)");
}

}  // namespace

SceneKey scene_key(const Scene& scene, const std::string& path) {
  const auto t = tokens(path);
  SceneKey key{path, ChangeKind::model, nullptr};
  auto unknown = [&]() -> std::invalid_argument { return std::invalid_argument(path + ": not a numeric key of the scene"); };
  auto need = [&](std::size_t count) {
    if (t.size() != count) throw unknown();
  };
  const std::string& head = t[0].first;
  if (head == "material" && t[0].second == 0) {
    need(2);
    key.set = material_key(path, t[1].first, [](Scene& s) -> Material& { return s.material; });
  } else if ((head == "engine" || head == "load") && t[0].second == 0) {
    need(2);
    const bool engine = head == "engine";
    auto rotor = [engine](Scene& s) -> Rotor& { return engine ? s.engine : s.load; };
    if (t[1].first == "inertia") key.set = [rotor](Scene& s, double v) { rotor(s).inertia = v; };
    else if (t[1].first == "torsional_stiffness") key.set = [rotor](Scene& s, double v) { rotor(s).torsional_stiffness = v; };
    else throw unknown();
  } else if (head == "mesh") {
    const int i = t[0].second - 1;
    if (i < 0 || i >= scene.n_meshes())
      throw std::invalid_argument(path + ": mesh index must be 1.." + std::to_string(scene.n_meshes()));
    if (t.size() < 2) throw unknown();
    const std::string& k = t[1].first;
    if (t.size() == 2 && t[1].second == 0) {
      key.kind = ChangeKind::meshes;
      if (k == "position_angle") key.set = [i](Scene& s, double v) { s.meshes[i].position_angle = v; };
      else if (k == "pressure_angle") key.set = [i](Scene& s, double v) { s.meshes[i].pressure_angle = v; };
      else if (k == "helix_angle") key.set = [i](Scene& s, double v) { s.meshes[i].helix_angle = v; };
      else if (k == "stiffness") key.set = [i](Scene& s, double v) { s.meshes[i].stiffness = v; };
      else throw unknown();
    } else if (k == "transmission_error" && t[1].second == 0) {
      // mesh[i].transmission_error.phase / .amplitude: every harmonic of that mesh at once.
      need(3);
      key.kind = ChangeKind::forcing;
      if (t[2].first == "amplitude")
        key.set = [i](Scene& s, double v) { for (auto& e : s.meshes[i].transmission_error) e.amplitude = v; };
      else if (t[2].first == "phase")
        key.set = [i](Scene& s, double v) { for (auto& e : s.meshes[i].transmission_error) e.phase = v; };
      else throw unknown();
    } else if (k == "transmission_error") {
      need(3);
      const int h = t[1].second - 1;
      if (h < 0 || h >= static_cast<int>(scene.meshes[i].transmission_error.size()))
        throw std::invalid_argument(path + ": mesh[" + std::to_string(i + 1) + "] has " +
                                    std::to_string(scene.meshes[i].transmission_error.size()) +
                                    " transmission_error entries");
      key.kind = ChangeKind::forcing;
      if (t[2].first == "amplitude") key.set = [i, h](Scene& s, double v) { s.meshes[i].transmission_error[h].amplitude = v; };
      else if (t[2].first == "phase") key.set = [i, h](Scene& s, double v) { s.meshes[i].transmission_error[h].phase = v; };
      else throw unknown();
    } else if ((k == "pinion" || k == "gear") && t[1].second == 0 && t.size() >= 3) {
      const bool pinion = k == "pinion";
      auto body = [i, pinion](Scene& s) -> GearBody& { return pinion ? s.meshes[i].pinion : s.meshes[i].gear; };
      const std::string& f = t[2].first;
      const int idx = t[2].second;
      if (t.size() == 3 && idx == 0) {
        if (f == "teeth") key.set = [body, path](Scene& s, double v) { body(s).teeth = to_integer(path, v); };
        else if (f == "pitch_radius") key.set = [body](Scene& s, double v) { body(s).pitch_radius = v; };
        else if (f == "face_width") key.set = [body](Scene& s, double v) { body(s).face_width = v; };
        else if (f == "outer_radius") key.set = [body](Scene& s, double v) { body(s).outer_radius = v; };
        else if (f == "bore_radius") key.set = [body](Scene& s, double v) { body(s).bore_radius = v; };
        else if (f == "mass") key.set = [body](Scene& s, double v) { body(s).mass = v; };
        else throw unknown();
        if (f == "teeth") key.kind = ChangeKind::forcing;  // teeth only set the mesh frequencies
      } else if (t.size() == 3 && f == "inertia" && idx >= 1 && idx <= 3) {
        const auto& b = pinion ? scene.meshes[i].pinion : scene.meshes[i].gear;
        if (!b.inertia) throw std::invalid_argument(path + ": the scene gives no inertia for this body to vary");
        key.set = [body, idx](Scene& s, double v) { (*body(s).inertia)[idx - 1] = v; };
      } else if (f == "bearing" && idx == 0 && t.size() == 4) {
        const std::string& c = t[3].first;
        const int ti = t[3].second;
        if (c == "x" && ti == 0) key.set = [body](Scene& s, double v) { body(s).bearing.x = v; };
        else if (c == "y" && ti == 0) key.set = [body](Scene& s, double v) { body(s).bearing.y = v; };
        else if (c == "z" && ti == 0) key.set = [body](Scene& s, double v) { body(s).bearing.z = v; };
        else if (c == "tilt" && (ti == 1 || ti == 2)) key.set = [body, ti](Scene& s, double v) { body(s).bearing.tilt[ti - 1] = v; };
        else throw unknown();
      } else if (f == "material" && idx == 0 && t.size() == 4) {
        key.set = material_key(path, t[3].first, [body](Scene& s) -> Material& {
          if (!body(s).material) body(s).material = s.material;
          return *body(s).material;
        });
      } else {
        throw unknown();
      }
    } else {
      throw unknown();
    }
  } else if (head == "countershaft") {
    const int i = t[0].second - 1;
    const int n = static_cast<int>(scene.countershafts.size());
    if (i < 0 || i >= n) throw std::invalid_argument(path + ": counter-shaft index must be 1.." + std::to_string(n));
    if (t.size() == 2 && t[1].second == 0) {
      const std::string& f = t[1].first;
      if (f == "length") key.set = [i](Scene& s, double v) { s.countershafts[i].length = v; };
      else if (f == "diameter") key.set = [i](Scene& s, double v) { s.countershafts[i].diameter = v; };
      else if (f == "bore_diameter") key.set = [i](Scene& s, double v) { s.countershafts[i].bore_diameter = v; };
      else if (f == "elements") key.set = [i, path](Scene& s, double v) { s.countershafts[i].elements = to_integer(path, v); };
      else throw unknown();
    } else if (t.size() == 3 && t[1].first == "material") {
      key.set = material_key(path, t[2].first, [i](Scene& s) -> Material& {
        if (!s.countershafts[i].material) s.countershafts[i].material = s.material;
        return *s.countershafts[i].material;
      });
    } else {
      throw unknown();
    }
  } else if (head == "rotation" && t.size() == 1 && t[0].second == 0) {
    // γ_1 = +1 (cw) or −1 (ccw); every later mesh turns opposite to the one before.
    key.kind = ChangeKind::meshes;
    key.set = [path](Scene& s, double v) {
      if (v != 1.0 && v != -1.0) throw std::invalid_argument(path + " = " + format_number(v) + ": must be 1 (cw) or -1 (ccw)");
      Rotation r = v > 0 ? Rotation::cw : Rotation::ccw;
      for (auto& m : s.meshes) {
        m.rotation = r;
        r = r == Rotation::cw ? Rotation::ccw : Rotation::cw;
      }
    };
  } else if (head == "damping" && t.size() == 2 && t[1].first == "modal_ratio") {
    key.kind = ChangeKind::forcing;
    key.set = [](Scene& s, double v) { s.modal_ratio = v; };
  } else if (head == "operating" && t.size() == 2 && t[1].first == "input_speed_rpm") {
    key.kind = ChangeKind::forcing;
    key.set = [](Scene& s, double v) { s.input_speed_rpm = v; };
  } else {
    throw unknown();
  }
  // the key's unit, from its last name
  const std::string& last = t.back().first;
  static const std::pair<const char*, const char*> units[] = {
      {"position_angle", "deg"}, {"pressure_angle", "deg"}, {"helix_angle", "deg"}, {"phase", "deg"},
      {"torsional_stiffness", "N m/rad"}, {"stiffness", "N/m"}, {"inertia", "kg m^2"}, {"x", "N/m"}, {"y", "N/m"},
      {"z", "N/m"}, {"tilt", "N m/rad"}, {"pitch_radius", "m"}, {"face_width", "m"}, {"outer_radius", "m"},
      {"bore_radius", "m"}, {"length", "m"}, {"diameter", "m"}, {"bore_diameter", "m"}, {"amplitude", "m"},
      {"mass", "kg"}, {"youngs_modulus", "Pa"}, {"density", "kg/m^3"}, {"input_speed_rpm", "rpm"}};
  for (const auto& [name, unit] : units)
    if (last == name) key.unit = unit;
  return key;
}

std::string axis_label(const SceneKey& key) { return key.path + (key.unit.empty() ? "" : " (" + key.unit + ")"); }

}  // namespace gearvib::lumped
