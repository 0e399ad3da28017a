// Static condensation of the FE stiffness onto reference nodes: a shaft between two rigid discs,
// condensed onto the discs' centres, against the Timoshenko beam between the discs' faces.
#include <cmath>
#include <cstdio>
#include <utility>

#include <gtest/gtest.h>

#include "fem_test_support.hpp"
#include "gearvib/lumped/timoshenko.hpp"

namespace gearvib::test {
namespace {

constexpr double kLength = 0.5, kShaftRadius = 0.02, kDiscRadius = 0.05, kDiscWidth = 0.01;

/// Two thin discs (tied whole to their reference nodes: rigid) joined by a shaft from centre to
/// centre, plus a small free disc far away (body 0 of the layout, which the mesher pairs with no
/// shaft). No springs: the condensed matrix is the structure's alone.
fem::Problem shaft_between_discs(double h) {
  fem::Layout layout;
  const auto disc = [&](const std::string& group, double x_centre, double radius) {
    fem::Cylinder c;
    c.group = group;
    c.start = Eigen::Vector3d(x_centre - 0.5 * kDiscWidth, 0.0, 0.0);
    c.length = kDiscWidth;
    c.outer_radius = radius;
    c.material = steel();
    return c;
  };
  layout.bodies = {disc("dummy", -1.0, 0.02), disc("disc_a", 0.0, kDiscRadius), disc("disc_b", kLength, kDiscRadius)};
  layout.centres = {Eigen::Vector3d(-1.0, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d(kLength, 0, 0)};
  fem::Cylinder shaft;
  shaft.group = "shaft";
  shaft.start = Eigen::Vector3d::Zero();
  shaft.length = kLength;
  shaft.outer_radius = kShaftRadius;
  shaft.material = steel();
  layout.shafts = {shaft};
  fem::MeshOptions mo;
  mo.element_size = h;
  mo.curvature_elements = 12;  // 10 mm on the shaft: the sizes asked below are not saturated
  fem::Problem p;
  p.mesh = fem::generate_mesh(layout, mo);
  p.materials.assign(p.mesh.groups.size(), steel());
  p.order = 2;
  for (const char* label : {"disc_a", "disc_b"}) {
    fem::ReferenceNode r;
    r.name = label;
    r.group = p.mesh.group_index(label);
    r.centre = layout.centres[r.group == p.mesh.group_index("disc_a") ? 1 : 2];
    r.tie = fem::Tie::body;
    r.offset = static_cast<int>(p.extra.size());
    for (const char* c : {"u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z"})
      p.extra.push_back({std::string(label) + "." + c, lumped::Family::axial});
    p.references.push_back(r);
  }
  p.extra_stiffness = Eigen::MatrixXd::Zero(12, 12);
  p.extra_mass = Eigen::VectorXd::Zero(12);
  p.expected_rigid = 12;
  p.frequency_estimate_hz = 300.0;
  return p;
}

/// dᵀKd for the unit relative deformations of the two end nodes: axial stretch, twist, clamped-
/// guided bending (relative u_y with no end rotation) and pure tilt (relative θ_z).
Eigen::Vector4d directional(const Eigen::MatrixXd& k) {
  const auto energy = [&](int component) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(12);
    d(component) = -0.5;
    d(6 + component) = 0.5;
    return d.dot(k * d);
  };
  return {energy(0), energy(3), 0.5 * (energy(1) + energy(2)), 0.5 * (energy(4) + energy(5))};
}

TEST(FemCondensation, AShaftBetweenRigidDiscsMatchesItsTimoshenkoBeamAndConvergesWithH) {
  // The beam between the discs' faces: the shaft inside each disc is held by the rigid disc.
  const lumped::BeamSection section = lumped::circular_section(steel().youngs_modulus, steel().poisson_ratio, kShaftRadius, 0.0);
  const Eigen::Vector4d beam = directional(lumped::timoshenko_stiffness(section, kLength - kDiscWidth));
  const char* const names[4] = {"axial", "torsion", "bending", "tilt"};
  Eigen::Vector4d previous = Eigen::Vector4d::Constant(1.0);
  // Coarse: 12 facets on the shaft's circle lose 4.5 % of its area and 9 % of its second moment,
  // so 8 %; finer (about 21 facets): within the 3 % the beam comparison is asked to meet.
  for (const auto& [h, tolerance] : {std::pair{0.012, 0.08}, std::pair{0.006, 0.03}}) {
    fem::SolveOptions o;
    o.modes = 1;
    o.condense = true;
    const fem::Solution s = fem::solve(shaft_between_discs(h), o);
    ASSERT_NE(s.status, gearvib::Status::failed) << s.message;
    ASSERT_EQ(s.condensed_stiffness.rows(), 12);
    // Rigid-body motions of the pair store no energy: K_c R = 0 for a common translation.
    Eigen::VectorXd common = Eigen::VectorXd::Zero(12);
    common(1) = common(7) = 1.0;
    EXPECT_LT((s.condensed_stiffness * common).norm(), 1e-6 * s.condensed_stiffness.norm());
    const Eigen::Vector4d fe = directional(s.condensed_stiffness);
    Eigen::Vector4d error;
    for (int k = 0; k < 4; ++k) {
      error(k) = std::abs(fe(k) - beam(k)) / beam(k);
      std::printf("h = %g: %-8s FE %.5g, beam %.5g, error %.3f %%\n", h, names[k], fe(k), beam(k), 100.0 * error(k));
      EXPECT_LT(error(k), tolerance) << names[k] << " at h = " << h;
    }
    EXPECT_LT(error.maxCoeff(), previous.maxCoeff()) << "h = " << h;
    previous = error;
  }
}

}  // namespace
}  // namespace gearvib::test
