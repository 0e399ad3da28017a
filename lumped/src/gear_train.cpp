#include "gearvib/lumped/gear_train.hpp"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "gearvib/lumped/effective.hpp"
#include "gearvib/lumped/mesh_spring.hpp"

namespace gearvib::lumped {

namespace {

constexpr double kDegree = M_PI / 180.0;

Body make_body(const GearBody& g, const Material& scene_material, double shaft_radius,
               std::string name, const Eigen::Vector3d& centre) {
  Body b;
  b.name = std::move(name);
  b.centre = centre;
  b.pitch_radius = g.pitch_radius;
  b.outer_radius = g.outer_radius.value_or(g.pitch_radius);
  b.inner_radius = g.bore_radius.value_or(shaft_radius);
  b.face_width = g.face_width;
  b.teeth = g.teeth;
  b.bearing = g.bearing;
  const double rho = g.material.value_or(scene_material).density;
  const double ro2 = b.outer_radius * b.outer_radius, ri2 = b.inner_radius * b.inner_radius;
  // An explicit mass replaces the disc's; the disc formulas for I then use that mass.
  b.mass = g.mass.value_or(rho * M_PI * (ro2 - ri2) * g.face_width);
  if (g.inertia) {
    b.inertia = Eigen::Vector3d((*g.inertia)[0], (*g.inertia)[1], (*g.inertia)[2]);
  } else {
    const double ix = b.mass * (ro2 + ri2) / 2.0;
    const double it = b.mass * (3.0 * (ro2 + ri2) + g.face_width * g.face_width) / 12.0;
    b.inertia = Eigen::Vector3d(ix, it, it);
  }
  return b;
}

}  // namespace

int GearTrain::n_rigid_shafts() const {
  int count = 0;
  for (const auto& s : shafts) count += s.model == ShaftModel::rigid;
  return count;
}

GearTrain make_gear_train(const Scene& scene, EffectiveStiffness effective) {
  if (const std::string error = validation_error(scene); !error.empty())
    throw std::invalid_argument(error);
  GearTrain train;
  train.calibration = scene.calibration;
  train.engine = {scene.engine.inertia, scene.engine.torsional_stiffness};
  train.load = {scene.load.inertia, scene.load.torsional_stiffness};

  for (const Countershaft& c : scene.countershafts) {
    Shaft s;
    // A calibrated shaft is elastic (its stiffness between its bodies is the calibration's); a
    // Timoshenko shaft keeps its stations and their masses (docs/compare.md, "The FE-calibrated lumped model").
    s.model = scene.calibration ? ShaftModel::timoshenko : c.model;
    s.elements = c.model == ShaftModel::rigid ? 1 : c.elements;
    s.length = c.length;
    s.outer_radius = 0.5 * c.diameter;
    s.inner_radius = 0.5 * c.bore_diameter;
    const Material& m = c.material.value_or(scene.material);
    s.density = m.density;
    s.section = circular_section(m.youngs_modulus, m.poisson_ratio, s.outer_radius, s.inner_radius);
    train.shafts.push_back(s);
  }

  const int n = scene.n_meshes();
  Eigen::Vector3d pinion_centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const GearPair& m = scene.meshes[i];
    const double beta = m.position_angle * kDegree;
    const Eigen::Vector3d d(0.0, std::cos(beta), std::sin(beta));
    const Eigen::Vector3d gear_centre =
        pinion_centre + (m.pinion.pitch_radius + m.gear.pitch_radius) * d;
    const std::string k = std::to_string(i + 1);
    const double pinion_shaft = i > 0 ? train.shafts[i - 1].outer_radius : 0.0;
    const double gear_shaft = i < n - 1 ? train.shafts[i].outer_radius : 0.0;
    train.bodies.push_back(make_body(m.pinion, scene.material, pinion_shaft, "pinion" + k, pinion_centre));
    train.bodies.push_back(make_body(m.gear, scene.material, gear_shaft, "gear" + k, gear_centre));

    MeshPair pair;
    pair.gamma = m.rotation == Rotation::cw ? 1 : -1;
    pair.stiffness = m.stiffness;
    pair.direction = d;
    const MeshAngles angles =
        mesh_angles(m.pressure_angle * kDegree, m.helix_angle * kDegree, beta, pair.gamma);
    pair.normal = line_of_action(angles, pair.gamma);
    pair.pitch_point = pinion_centre + m.pinion.pitch_radius * d;
    pair.coupling = mesh_coupling_vector(pair.normal, pair.pitch_point, pinion_centre, gear_centre);
    if (scene.calibration)  // the FE's path from the bodies' coordinates to the teeth, in series
      std::tie(pair.coupling, pair.stiffness) =
          calibrated_mesh(*scene.calibration, i, pair.coupling, pair.pitch_point, pinion_centre, gear_centre, m.stiffness);
    train.meshes.push_back(pair);

    if (i < n - 1) pinion_centre = gear_centre + Eigen::Vector3d(train.shafts[i].length, 0.0, 0.0);
  }
  // A calibrated train's stiffnesses are the FE's (read_scene refuses both tables in one file;
  // compare's calibrated model of an updated scene is the FE's, not the factors').
  if (effective == EffectiveStiffness::applied && !scene.calibration)
    for (const auto& [path, factor] : scene.effective.factors) scale_stiffness(train, stiffness_key(scene, path), factor);
  return train;
}

}  // namespace gearvib::lumped
