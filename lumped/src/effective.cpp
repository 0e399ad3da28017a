#include "gearvib/lumped/effective.hpp"

#include <optional>
#include <stdexcept>

#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/lumped/gear_train.hpp"

namespace gearvib::lumped {

namespace {

constexpr const char* kBearingDirection[5] = {"x", "y", "z", "tilt[1]", "tilt[2]"};

double& bearing_value(Bearing& b, int direction) {
  switch (direction) {
    case 0: return b.x;
    case 1: return b.y;
    case 2: return b.z;
    case 3: return b.tilt[0];
    default: return b.tilt[1];
  }
}

}  // namespace

std::vector<StiffnessKey> stiffness_keys(const Scene& scene) {
  using Kind = StiffnessKey::Kind;
  std::vector<StiffnessKey> keys;
  for (int i = 0; i < scene.n_meshes(); ++i) {
    const std::string mesh = "mesh[" + std::to_string(i + 1) + "]";
    keys.push_back({Kind::mesh, i, 0, mesh + ".stiffness"});
    for (int side = 0; side < 2; ++side)
      for (int d = 0; d < 5; ++d)
        keys.push_back({Kind::bearing, 2 * i + side, d,
                        mesh + (side ? ".gear" : ".pinion") + ".bearing." + kBearingDirection[d]});
  }
  for (std::size_t i = 0; i < scene.countershafts.size(); ++i) {
    const std::string shaft = "countershaft[" + std::to_string(i + 1) + "]";
    const int k = static_cast<int>(i);
    keys.push_back({Kind::shaft_axial, k, 0, shaft + ".axial_stiffness"});
    keys.push_back({Kind::shaft_torsion, k, 0, shaft + ".torsional_stiffness"});
    if (scene.countershafts[i].model != ShaftModel::rigid) keys.push_back({Kind::shaft_bending, k, 0, shaft + ".bending_stiffness"});
  }
  keys.push_back({Kind::engine, 0, 0, "engine.torsional_stiffness"});
  keys.push_back({Kind::load, 0, 0, "load.torsional_stiffness"});
  return keys;
}

namespace {

/// The key at `path` parsed directly (every lumped model build looks its factors up: a sweep's
/// every point), none when it is not one.
std::optional<StiffnessKey> parse_key(const Scene& scene, const std::string& path) {
  using Kind = StiffnessKey::Kind;
  if (path == "engine.torsional_stiffness") return StiffnessKey{Kind::engine, 0, 0, path};
  if (path == "load.torsional_stiffness") return StiffnessKey{Kind::load, 0, 0, path};
  // `head[i]`: i (0-based, 1 ≤ i + 1 ≤ count, no leading zero) and what follows, else −1.
  std::string rest;
  const auto indexed = [&](const std::string& head, std::size_t count) -> int {
    const std::string open = head + "[";
    if (path.compare(0, open.size(), open) != 0) return -1;
    const auto close = path.find(']', open.size());
    if (close == std::string::npos || close == open.size() || close - open.size() > 6 || path[open.size()] == '0') return -1;
    for (std::size_t c = open.size(); c < close; ++c)
      if (path[c] < '0' || path[c] > '9') return -1;
    const int i = std::stoi(path.substr(open.size(), close - open.size())) - 1;
    if (i < 0 || static_cast<std::size_t>(i) >= count) return -1;
    rest = path.substr(close + 1);
    return i;
  };
  if (const int i = indexed("mesh", scene.meshes.size()); i >= 0) {
    if (rest == ".stiffness") return StiffnessKey{Kind::mesh, i, 0, path};
    for (int side = 0; side < 2; ++side) {
      const std::string prefix = side ? ".gear.bearing." : ".pinion.bearing.";
      if (rest.compare(0, prefix.size(), prefix) != 0) continue;
      for (int d = 0; d < 5; ++d)
        if (rest.compare(prefix.size(), std::string::npos, kBearingDirection[d]) == 0) return StiffnessKey{Kind::bearing, 2 * i + side, d, path};
    }
  }
  if (const int i = indexed("countershaft", scene.countershafts.size()); i >= 0) {
    if (rest == ".axial_stiffness") return StiffnessKey{Kind::shaft_axial, i, 0, path};
    if (rest == ".torsional_stiffness") return StiffnessKey{Kind::shaft_torsion, i, 0, path};
    if (rest == ".bending_stiffness" && scene.countershafts[static_cast<std::size_t>(i)].model != ShaftModel::rigid)
      return StiffnessKey{Kind::shaft_bending, i, 0, path};
  }
  return std::nullopt;
}

}  // namespace

StiffnessKey stiffness_key(const Scene& scene, const std::string& path) {
  if (auto key = parse_key(scene, path)) return *key;
  std::vector<std::string> paths;
  for (auto& key : stiffness_keys(scene)) {
    if (key.path == path) return key;
    paths.push_back(key.path);
  }
  throw std::invalid_argument("'" + path + "' is not a stiffness of the scene's lumped model" + io::did_you_mean(path, paths) +
                              " (the stiffnesses: mesh[i].stiffness, mesh[i].pinion|gear.bearing.x|y|z|tilt[1]|tilt[2], "
                              "countershaft[i].axial_stiffness|torsional_stiffness|bending_stiffness, engine.torsional_stiffness, "
                              "load.torsional_stiffness)");
}

double stiffness_of(const GearTrain& train, const StiffnessKey& key) {
  using Kind = StiffnessKey::Kind;
  const auto at = [](const auto& v, int i) -> const auto& { return v.at(static_cast<std::size_t>(i)); };
  switch (key.kind) {
    case Kind::mesh: return at(train.meshes, key.index).stiffness;
    case Kind::bearing: {
      Bearing b = at(train.bodies, key.index).bearing;
      return bearing_value(b, key.direction);
    }
    case Kind::shaft_axial: return at(train.shafts, key.index).section.axial_rigidity();
    case Kind::shaft_torsion: return at(train.shafts, key.index).section.torsional_rigidity();
    case Kind::shaft_bending: {
      const BeamSection& s = at(train.shafts, key.index).section;
      return s.bending_factor * s.youngs_modulus * s.second_moment;
    }
    case Kind::engine: return train.engine.stiffness;
    case Kind::load: return train.load.stiffness;
  }
  return 0.0;
}

void scale_stiffness(GearTrain& train, const StiffnessKey& key, double factor) {
  using Kind = StiffnessKey::Kind;
  const auto at = [](auto& v, int i) -> auto& { return v.at(static_cast<std::size_t>(i)); };
  switch (key.kind) {
    case Kind::mesh: at(train.meshes, key.index).stiffness *= factor; break;
    case Kind::bearing: bearing_value(at(train.bodies, key.index).bearing, key.direction) *= factor; break;
    case Kind::shaft_axial: at(train.shafts, key.index).section.axial_factor *= factor; break;
    case Kind::shaft_torsion: at(train.shafts, key.index).section.torsion_factor *= factor; break;
    case Kind::shaft_bending: at(train.shafts, key.index).section.bending_factor *= factor; break;
    case Kind::engine: train.engine.stiffness *= factor; break;
    case Kind::load: train.load.stiffness *= factor; break;
  }
}

std::string effective_table(const Effective& effective) {
  std::string out =
      "# The lumped model's effective stiffnesses: factors on the stiffnesses above, applied by the lumped\n"
      "# model only (the FE model ignores this table). docs/update.md.\n[effective]\n";
  if (!effective.origin.empty()) out += "origin = " + io::toml_quote(effective.origin) + "\n";
  out += "[effective.factors]\n";
  for (const auto& [key, factor] : effective.factors) out += io::toml_quote(key) + " = " + io::format("%.17g", factor) + "\n";
  return out;
}

}  // namespace gearvib::lumped
