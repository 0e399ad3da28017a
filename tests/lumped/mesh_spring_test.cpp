// The mesh spring: the library builds w from n·(u_g(P) − u_p(P)) with rigid-body kinematics;
// here it is checked against the paper's eq. (3b–c) written out term by term.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gearvib/lumped/mesh_spring.hpp"

namespace gearvib::lumped {
namespace {

/// Eq. (3): δ = τ_g − τ_p as a 12-vector over {u_p, u_g}, exactly as printed in the paper.
Eigen::Matrix<double, 12, 1> paper_eq3(double phi, double psi, double beta, int gamma, double rp,
                                       double rg) {
  const double phit = std::atan(std::tan(phi) / std::cos(psi));
  const double psit = std::asin(std::cos(phi) * std::sin(psi));
  const double alpha = gamma > 0 ? M_PI + beta + phit : beta - phit;
  const double s = std::sin(psit), c = std::cos(psit);
  Eigen::Matrix<double, 12, 1> tau_p, tau_g;
  tau_p << gamma * s, -std::sin(alpha) * c, std::cos(alpha) * c, -gamma * rp * std::cos(phit) * c,
      gamma * rp * std::sin(beta) * s, -gamma * rp * std::cos(beta) * s, Eigen::Matrix<double, 6, 1>::Zero();
  tau_g << Eigen::Matrix<double, 6, 1>::Zero(), gamma * s, -std::sin(alpha) * c, std::cos(alpha) * c,
      gamma * rg * std::cos(phit) * c, -gamma * rg * std::sin(beta) * s, gamma * rg * std::cos(beta) * s;
  return tau_g - tau_p;
}

TEST(MeshSpring, GeometricFormEqualsPaperEquation3) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kTol = 1e-14;  // both are a few products of O(1) terms
  for (int trial = 0; trial < 500; ++trial) {
    const double phi = (5.0 + 30.0 * unit(rng)) * M_PI / 180.0;
    const double psi = (-45.0 + 90.0 * unit(rng)) * M_PI / 180.0;
    const double beta = 2.0 * M_PI * unit(rng);
    const int gamma = trial % 2 ? 1 : -1;
    const double rp = 0.01 + 0.2 * unit(rng), rg = 0.01 + 0.2 * unit(rng);
    const Eigen::Vector3d d(0.0, std::cos(beta), std::sin(beta));
    const Eigen::Vector3d cp(0.3 * unit(rng), 0.1 * unit(rng), -0.1 * unit(rng));
    const Eigen::Vector3d cg = cp + (rp + rg) * d;
    const Eigen::Vector3d n = line_of_action(mesh_angles(phi, psi, beta, gamma), gamma);
    EXPECT_NEAR(n.norm(), 1.0, kTol);
    const auto w = mesh_coupling_vector(n, cp + rp * d, cp, cg);
    const auto expected = paper_eq3(phi, psi, beta, gamma, rp, rg);
    for (int k = 0; k < 12; ++k) EXPECT_NEAR(w(k), expected(k), kTol) << "entry " << k << " trial " << trial;
  }
}

TEST(MeshSpring, RigidRollingLeavesTheMeshUndeformed) {
  // Pinion turning by θ and gear by −θ r_p/r_g roll without deforming the mesh.
  const double rp = 0.04, rg = 0.07;
  const double beta = 0.7;
  const Eigen::Vector3d d(0.0, std::cos(beta), std::sin(beta));
  for (int gamma : {1, -1}) {
    const Eigen::Vector3d n = line_of_action(mesh_angles(0.35, 0.3, beta, gamma), gamma);
    const auto w = mesh_coupling_vector(n, rp * d, Eigen::Vector3d::Zero(), (rp + rg) * d);
    Eigen::Matrix<double, 12, 1> u = Eigen::Matrix<double, 12, 1>::Zero();
    u(3) = 1e-3;
    u(9) = -1e-3 * rp / rg;
    EXPECT_NEAR(w.dot(u), 0.0, 1e-18);
    // A common translation of both bodies does not deform it either.
    u.setZero();
    u(1) = u(7) = 2e-6;
    u(2) = u(8) = -1e-6;
    EXPECT_NEAR(w.dot(u), 0.0, 1e-20);
  }
}

}  // namespace
}  // namespace gearvib::lumped
