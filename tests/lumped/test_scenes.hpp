#pragma once
// Scenes generated in code for the tests and benchmarks: plausible steel gear trains of any n.

#include "gearvib/lumped/scene.hpp"

namespace gearvib::test {

/// Options of generic_scene().
struct SceneOptions {
  lumped::ShaftModel shaft_model = lumped::ShaftModel::timoshenko;
  double helix_angle = 0.0;     ///< degrees, every mesh
  double position_step = 30.0;  ///< β_i = (i − 1) · step, degrees
  bool first_cw = true;
  int elements = 1;
};

/// n meshes of 30/45-tooth steel gears (module 3 mm), 20 mm face, k_m = 4e8 N/m, bearings
/// 5e8 N/m, 150 mm counter-shafts of 40 mm diameter, engine and load 0.05 kg m² on 2e3 N m/rad.
lumped::Scene generic_scene(int n, const SceneOptions& options = {});

/// A lumped::GearBody with explicit mass and inertia and the given bearing.
lumped::GearBody point_body(double pitch_radius, double mass, double ix, double it,
                            double bearing);

}  // namespace gearvib::test
