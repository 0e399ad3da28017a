// Przemieniecki's Timoshenko element against closed-form cantilever deflections.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "gearvib/lumped/timoshenko.hpp"

namespace gearvib::lumped {
namespace {

constexpr double kTol = 1e-12;  // a 6 × 6 solve of a well-conditioned, exact element

Eigen::Matrix<double, 6, 1> cantilever_tip(const BeamSection& s, double L,
                                           const Eigen::Matrix<double, 6, 1>& load) {
  const auto k = timoshenko_stiffness(s, L);
  return k.bottomRightCorner<6, 6>().ldlt().solve(load);
}

TEST(Timoshenko, CowperCoefficientOfSolidAndThinSections) {
  EXPECT_NEAR(cowper_shear_coefficient(0.3, 0.0), 6.0 * 1.3 / 8.8, 1e-15);
  // Thin-walled tube, m → 1: κ → 2(1+ν)/(4+3ν) (Cowper 1966, Table 1).
  EXPECT_NEAR(cowper_shear_coefficient(0.3, 0.999999), 2.6 / 4.9, 1e-6);
}

TEST(Timoshenko, CantileverTipDeflectionIsBendingPlusShear) {
  for (double L : {0.02, 0.2, 2.0}) {  // stubby (Φ ≫ 1) to slender
    const BeamSection s = circular_section(2.06e11, 0.3, 0.02, 0.008);
    const double EI = s.youngs_modulus * s.second_moment;
    const double kGA = s.shear_coefficient * s.shear_modulus * s.area;
    const double P = 1000.0, M = 50.0;
    Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
    f(1) = P;  // force along y
    auto u = cantilever_tip(s, L, f);
    const double v = P * L * L * L / (3.0 * EI) + P * L / kGA;
    EXPECT_NEAR(u(1), v, kTol * v) << "L = " << L;
    EXPECT_NEAR(u(5), P * L * L / (2.0 * EI), kTol * P * L * L / EI);  // θ_z = ∂u_y/∂x > 0
    f.setZero();
    f(2) = P;  // force along z: θ_y = −∂u_z/∂x < 0
    u = cantilever_tip(s, L, f);
    EXPECT_NEAR(u(2), v, kTol * v);
    EXPECT_NEAR(u(4), -P * L * L / (2.0 * EI), kTol * P * L * L / EI);
    f.setZero();
    f(5) = M;  // end moment about z
    u = cantilever_tip(s, L, f);
    EXPECT_NEAR(u(5), M * L / EI, kTol * M * L / EI);
    EXPECT_NEAR(u(1), M * L * L / (2.0 * EI), kTol * M * L * L / EI);
    f.setZero();
    f(0) = P, f(3) = M;  // axial force and torque
    u = cantilever_tip(s, L, f);
    EXPECT_NEAR(u(0), P * L / (s.youngs_modulus * s.area), 1e-12 * u(0));
    EXPECT_NEAR(u(3), M * L / (s.shear_modulus * s.polar_moment), 1e-12 * u(3));
  }
}

TEST(Timoshenko, RigidBodyMotionsCostNoEnergy) {
  const BeamSection s = circular_section(2.06e11, 0.3, 0.025, 0.0);
  const double L = 0.3;
  const auto k = timoshenko_stiffness(s, L);
  EXPECT_NEAR((k - k.transpose()).norm(), 0.0, 0.0);
  // Translations, and rotations about the first node: u(x) = u0 + θ × (x, 0, 0).
  for (int c = 0; c < 6; ++c) {
    Eigen::Matrix<double, 12, 1> u = Eigen::Matrix<double, 12, 1>::Zero();
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
    (c < 3 ? t : r)(c % 3) = 1.0;
    const Eigen::Vector3d tip = t + r.cross(Eigen::Vector3d(L, 0.0, 0.0));
    u << t, r, tip, r;
    EXPECT_LT((k * u).norm(), 1e-9 * k.norm()) << "motion " << c;
  }
}

}  // namespace
}  // namespace gearvib::lumped
