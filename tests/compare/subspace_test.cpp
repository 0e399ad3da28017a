// Subspace comparison, cross-orthogonality, COMAC and clusters.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "gearvib/compare/mac.hpp"
#include "gearvib/compare/subspace.hpp"

namespace gearvib::compare {
namespace {

TEST(Subspace, RecoversARotationInsideARepeatedPair) {
  // Two mass-normalised modes stand in for a repeated pair, whose basis any solver may return
  // rotated within its plane: here by 37°. Single-vector MAC says the pair disagrees; the
  // principal angles say the subspaces are the same.
  Eigen::VectorXd mass(6);
  mass << 2.0, 2.0, 1.0, 0.5, 3.0, 1.5;
  const Eigen::MatrixXd M = mass.asDiagonal();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Random(6, 6);
  Eigen::MatrixXd K = r * r.transpose() + Eigen::MatrixXd::Identity(6, 6);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> s(K, M);
  const Eigen::MatrixXd phi = s.eigenvectors();
  const Eigen::MatrixXd pair = phi.middleCols(1, 2);
  const double a = 37.0 * M_PI / 180.0;
  Eigen::Matrix2d rot;
  rot << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const Eigen::MatrixXd rotated = pair * rot;
  const Eigen::MatrixXd single = mac(pair, rotated, M);
  EXPECT_LT(single(0, 0), 0.7);  // cos² 37° = 0.64
  const Eigen::VectorXd cosines = principal_cosines(pair, rotated, M);
  ASSERT_EQ(cosines.size(), 2);
  EXPECT_NEAR(cosines(0), 1.0, 1e-12);
  EXPECT_NEAR(cosines(1), 1.0, 1e-12);
  // A different pair: the principal cosines fall.
  const Eigen::VectorXd other = principal_cosines(pair, phi.middleCols(3, 2), M);
  EXPECT_LT(other(0), 1e-10);  // M-orthogonal modes
  // And rotated against the original set: cross-orthogonality is the rotation itself.
  const Eigen::MatrixXd xor_matrix = cross_orthogonality(pair, rotated, M);
  EXPECT_LT((xor_matrix - rot).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Subspace, RejectsRankDeficientSets) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(5, 2);
  A.col(1) = 2.0 * A.col(0);
  EXPECT_THROW(principal_cosines(A, Eigen::MatrixXd::Random(5, 2), Eigen::MatrixXd::Identity(5, 5)),
               std::invalid_argument);
}

TEST(Comac, IsOneWhereTheSetsAgreeAndLowWhereTheyDiffer) {
  Eigen::MatrixXd A(4, 3);
  A << 1.0, 0.5, -0.2, 0.3, -1.0, 0.8, 0.7, 0.6, 0.1, -0.4, 0.2, 1.0;
  Eigen::MatrixXd B = A;
  B.col(1) *= -1.0;           // sign flips do not matter
  B(2, 0) = -5.0 * A(2, 0);   // coordinate 2 disagrees in one mode
  B(2, 1) = 0.0;
  B(2, 2) = 4.0 * A(2, 1);
  const Eigen::VectorXd c = comac(A, B);
  EXPECT_NEAR(c(0), 1.0, 1e-14);
  EXPECT_NEAR(c(1), 1.0, 1e-14);
  EXPECT_NEAR(c(3), 1.0, 1e-14);
  // Row 2: A = (0.7, 0.6, 0.1), B = (−3.5, 0, 2.4): (2.45 + 0.24)² / (0.86 · 18.01) = 0.467.
  EXPECT_NEAR(c(2), 2.69 * 2.69 / (0.86 * 18.01), 1e-12);
}

TEST(Clusters, GroupsNearRepeatedRoots) {
  Eigen::VectorXd f(6);
  f << 100.0, 100.05, 250.0, 400.0, 400.2, 400.3;
  const auto g = clusters(f, 1e-3);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(g[1], (std::vector<int>{2}));
  EXPECT_EQ(g[2], (std::vector<int>{3, 4, 5}));
}

}  // namespace
}  // namespace gearvib::compare
