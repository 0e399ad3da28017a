#include "gearvib/lumped/effective.hpp"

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

StiffnessKey stiffness_key(const Scene& scene, const std::string& path) {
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
