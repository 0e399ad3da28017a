#include "test_scenes.hpp"

namespace gearvib::test {

lumped::Scene generic_scene(int n, const SceneOptions& o) {
  lumped::Scene s;
  s.title = "generated n = " + std::to_string(n);
  s.material = {2.06e11, 0.3, 7850.0};
  s.engine = {0.05, 2.0e3};
  s.load = {0.05, 2.0e3};
  for (int i = 0; i < n; ++i) {
    lumped::GearPair m;
    m.rotation = (i % 2 == 0) == o.first_cw ? lumped::Rotation::cw : lumped::Rotation::ccw;
    m.position_angle = i * o.position_step;
    m.pressure_angle = 20.0;
    m.helix_angle = o.helix_angle;
    m.stiffness = 4.0e8;
    m.pinion.teeth = 30;
    m.pinion.pitch_radius = 0.045;
    m.pinion.face_width = 0.02;
    m.gear.teeth = 45;
    m.gear.pitch_radius = 0.0675;
    m.gear.face_width = 0.02;
    m.pinion.bearing = {2e8, 5e8, 5e8, {0.0, 0.0}};
    m.gear.bearing = {2e8, 5e8, 5e8, {0.0, 0.0}};
    s.meshes.push_back(m);
  }
  for (int i = 0; i + 1 < n; ++i) {
    lumped::Countershaft c;
    c.length = 0.15;
    c.diameter = 0.04;
    c.model = o.shaft_model;
    c.elements = o.shaft_model == lumped::ShaftModel::rigid ? 1 : o.elements;
    s.countershafts.push_back(c);
  }
  return s;
}

lumped::GearBody point_body(double pitch_radius, double mass, double ix, double it, double bearing) {
  lumped::GearBody b;
  b.teeth = 40;
  b.pitch_radius = pitch_radius;
  b.face_width = 0.02;
  b.mass = mass;
  b.inertia = std::array<double, 3>{ix, it, it};
  b.bearing = {bearing, bearing, bearing, {0.0, 0.0}};
  return b;
}

}  // namespace gearvib::test
