// The modal assurance criterion.
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "gearvib/compare/mac.hpp"

namespace gearvib::compare {
namespace {

TEST(Mac, OfAnOrthogonalSetWithItselfIsTheIdentity) {
  Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(8, 8)).householderQ();
  const Eigen::MatrixXd m = mac(q, q);
  EXPECT_LT((m - Eigen::MatrixXd::Identity(8, 8)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Mac, IsInvariantToScaleAndSign) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(6, 4), b = Eigen::MatrixXd::Random(6, 3);
  Eigen::MatrixXd scaled = a;
  scaled.col(0) *= -3.0;
  scaled.col(2) *= 1e-6;
  EXPECT_LT((mac(a, b) - mac(scaled, b)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(mac(a.col(1), -7.0 * a.col(1))(0, 0), 1.0, 1e-15);
}

TEST(Mac, WeightedMacTurnsMassOrthogonalModesIntoTheIdentity) {
  // Generalized eigenvectors of (K, M) are M-orthogonal, not orthogonal: the plain MAC has
  // off-diagonal terms, the mass-weighted one has none.
  const Eigen::MatrixXd r = Eigen::MatrixXd::Random(5, 5);
  const Eigen::MatrixXd K = r * r.transpose() + Eigen::MatrixXd::Identity(5, 5);
  Eigen::VectorXd mass(5);
  mass << 1.0, 100.0, 0.01, 3.0, 0.5;
  const Eigen::MatrixXd M = mass.asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> s(K, M);
  const Eigen::MatrixXd phi = s.eigenvectors();
  EXPECT_LT((mac(phi, phi, M) - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::MatrixXd plain = mac(phi, phi);
  EXPECT_GT((plain - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Mac, ZeroColumnGivesZero) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(4, 2);
  a.col(1).setZero();
  const Eigen::MatrixXd m = mac(a, a);
  EXPECT_EQ(m(1, 1), 0.0);
  EXPECT_EQ(m(0, 1), 0.0);
}

}  // namespace
}  // namespace gearvib::compare
