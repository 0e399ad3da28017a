// The rank-one mode update against a dense solve of the updated matrix: random stiffnesses, and
// the deflation cases (a vector that misses modes, repeated and zero eigenvalues, one or two
// poles left).
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "rank_one.hpp"

namespace gearvib::lumped {
namespace {

// The resolvent G (K − σM)^-1 G' of the probes, Σ_r (gᵀφ_r)(hᵀφ_r) / (ω_r² − σ): what the
// response takes of the modes, free of the shapes' signs and of rotations within repeated modes.
Eigen::MatrixXd resolvent(const Eigen::VectorXd& lambda, const Eigen::MatrixXd& projections, double sigma) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(projections.cols(), projections.cols());
  for (Eigen::Index r = 0; r < lambda.size(); ++r)
    sum += projections.row(r).transpose() * projections.row(r) / (lambda(r) - sigma);
  return sum;
}

void expect_matches_dense(const Eigen::MatrixXd& k0, const Eigen::VectorXd& mass, double k, const Eigen::VectorXd& v,
                          const std::string& what) {
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  const Eigen::Index n = k0.rows();
  Eigen::MatrixXd probes(n, 3);
  for (Eigen::Index i = 0; i < probes.size(); ++i) probes.data()[i] = normal(random);
  probes.col(2) = v;  // the updated spring's own deflection, as a sweep's δ output
  const SpectralBase base = spectral_base(k0, mass);
  ASSERT_TRUE(base.ok);
  RankOneModes update;
  ASSERT_TRUE(rank_one_modes(base, k, v, probes, update)) << what;

  const Eigen::MatrixXd k1 = k0 + k * v * v.transpose();
  const SpectralBase dense = spectral_base(k1, mass);
  const Eigen::MatrixXd dense_projections = dense.shapes.transpose() * probes;
  const double top = dense.eigenvalues.cwiseAbs().maxCoeff();
  for (Eigen::Index r = 0; r < n; ++r)
    EXPECT_NEAR(update.eigenvalues(r), dense.eigenvalues(r), 1e-13 * top) << what << ", mode " << r;
  // shapes: mass-orthonormal projections reproduce Σ_r (gᵀφ_r)² / ω_r² … at shifts between modes
  const Eigen::Index a = (n - 1) / 2;  // a shift between two middle modes (below the only one for n = 1)
  const double between = n >= 2 ? 0.5 * (dense.eigenvalues(a) + dense.eigenvalues(a + 1)) : 0.5 * dense.eigenvalues(0);
  for (double sigma : {-0.37 * top, between}) {
    const Eigen::MatrixXd a = resolvent(update.eigenvalues, update.projections, sigma);
    const Eigen::MatrixXd b = resolvent(dense.eigenvalues, dense_projections, sigma);
    EXPECT_LT((a - b).norm(), 1e-10 * b.norm()) << what << ", shift " << sigma;
  }
  // each mode's own products, where the modes are apart
  for (Eigen::Index r = 0; r < n; ++r) {
    const double gap = std::min(r > 0 ? dense.eigenvalues(r) - dense.eigenvalues(r - 1) : top,
                                r + 1 < n ? dense.eigenvalues(r + 1) - dense.eigenvalues(r) : top);
    if (gap < 1e-6 * top) continue;
    for (Eigen::Index g = 0; g < probes.cols(); ++g)
      EXPECT_NEAR(std::abs(update.projections(r, g)), std::abs(dense_projections(r, g)),
                  1e-9 * dense_projections.col(g).cwiseAbs().maxCoeff())
          << what << ", mode " << r << ", probe " << g;
  }
}

Eigen::MatrixXd random_stiffness(int n, std::mt19937& random) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd b(n, n);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = normal(random);
  return 1e7 * b * b.transpose();
}

TEST(RankOne, RandomStiffnessesMatchTheDenseSolve) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> uniform(0.5, 20.0);
  std::normal_distribution<double> normal;
  for (int n : {1, 2, 3, 8, 30}) {
    Eigen::VectorXd mass(n), v(n);
    for (int i = 0; i < n; ++i) mass(i) = uniform(random), v(i) = normal(random);
    const Eigen::MatrixXd k0 = random_stiffness(n, random);
    for (double k : {1e3, 1e7, 1e11})  // soft, alike, stiff against K0
      expect_matches_dense(k0, mass, k, v, "n = " + std::to_string(n) + ", k = " + std::to_string(k));
  }
}

TEST(RankOne, DeflatedModesAreKeptAndPairsOfEqualModesAreRotated) {
  // two identical blocks and a free body: every base eigenvalue repeated, two of them zero
  std::mt19937 random(7);
  const int half = 6;
  const Eigen::MatrixXd block = random_stiffness(half, random);
  Eigen::MatrixXd k0 = Eigen::MatrixXd::Zero(2 * half + 2, 2 * half + 2);
  k0.block(0, 0, half, half) = block;
  k0.block(half, half, half, half) = block;
  const Eigen::VectorXd mass = Eigen::VectorXd::Ones(2 * half + 2);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(2 * half + 2);
  v(0) = 1.0, v(half) = -0.5, v(2 * half) = 1.0, v(2 * half + 1) = -1.0;  // couples both copies and both free bodies
  expect_matches_dense(k0, mass, 3e7, v, "repeated modes");
  // a spring that touches one copy only: the other copy's modes are deflated as they were
  Eigen::VectorXd w = Eigen::VectorXd::Zero(2 * half + 2);
  w(1) = 1.0;
  expect_matches_dense(k0, mass, 3e7, w, "one copy");
  // one pole or two left after deflation
  Eigen::MatrixXd diagonal = Eigen::VectorXd::LinSpaced(6, 1e6, 6e6).asDiagonal();
  Eigen::VectorXd one = Eigen::VectorXd::Zero(6), two = Eigen::VectorXd::Zero(6);
  one(2) = 1.0;
  two(1) = 1.0, two(4) = 2.0;
  expect_matches_dense(diagonal, Eigen::VectorXd::Ones(6), 5e5, one, "one pole");
  expect_matches_dense(diagonal, Eigen::VectorXd::Ones(6), 5e5, two, "two poles");
}

TEST(RankOne, ANullUpdateLeavesTheModes) {
  std::mt19937 random(2);
  const Eigen::MatrixXd k0 = random_stiffness(5, random);
  const SpectralBase base = spectral_base(k0, Eigen::VectorXd::Ones(5));
  RankOneModes update;
  const Eigen::MatrixXd probes = Eigen::MatrixXd::Identity(5, 2);
  ASSERT_TRUE(rank_one_modes(base, 0.0, Eigen::VectorXd::Ones(5), probes, update));
  EXPECT_EQ(update.eigenvalues, base.eigenvalues);
  ASSERT_TRUE(rank_one_modes(base, 1e6, Eigen::VectorXd::Zero(5), probes, update));
  EXPECT_EQ(update.eigenvalues, base.eigenvalues);
  EXPECT_EQ(update.projections, base.shapes.transpose() * probes);
}

}  // namespace
}  // namespace gearvib::lumped
