// The verdict of correlate(): a set against itself, scaled and flipped, a rotated repeated pair,
// a shifted frequency, a missing mode and disagreeing rigid-body counts.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/compare/correlate.hpp"

namespace gearvib::compare {
namespace {

/// Modes of a diagonal system: frequencies given, shapes random M-orthonormal, one rigid mode.
ModeSet random_set(const Eigen::VectorXd& hz, const Eigen::MatrixXd& w, unsigned seed) {
  std::srand(seed);
  const int n = static_cast<int>(w.rows());
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, hz.size() + 1);
  // w-orthonormalise (Gram–Schmidt): distinct, independent shapes.
  for (int j = 0; j < a.cols(); ++j) {
    for (int k = 0; k < j; ++k) a.col(j) -= a.col(k).dot(w * a.col(j)) * a.col(k);
    a.col(j) /= std::sqrt(a.col(j).dot(w * a.col(j)));
  }
  ModeSet s;
  s.n_rigid = 1;
  s.frequencies_hz.resize(hz.size() + 1);
  s.frequencies_hz << 0.0, hz;
  s.shapes = a;
  return s;
}

Eigen::MatrixXd weight(int n) {
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = i % 6 < 3 ? 2.0 : 1e-3;  // masses and inertias
  return d.asDiagonal();
}

TEST(Correlate, ASetAgainstItselfPassesWithUnitMacWhateverTheScaleAndSign) {
  const Eigen::MatrixXd w = weight(14);
  Eigen::VectorXd hz(6);
  hz << 100, 250, 400, 800, 1200, 2000;
  const ModeSet a = random_set(hz, w, 1);
  ModeSet b = a;
  b.shapes.col(2) *= -3.7;
  b.shapes.col(5) *= 1e-4;
  // Every lumped mode is in the band, but the FE modes reach only 2000 / 1.03 Hz: the 2000 Hz
  // mode is not checked, and that fails the verdict.
  const Correlation unreached = correlate(a, b, w);
  EXPECT_FALSE(unreached.pass);
  EXPECT_NEAR(unreached.band_max_hz, 2000.0, 1e-9);
  EXPECT_NEAR(unreached.reach_hz, 2000 / 1.03, 1e-9);
  EXPECT_EQ(unreached.not_checked, std::vector<int>{5});
  EXPECT_NE(unreached.summary.find("1 not checked (the FE modes reach 1942 Hz)"), std::string::npos) << unreached.summary;
  // A band the FE modes reach: it passes, and the mode above it is listed as outside.
  CorrelationOptions narrow;
  narrow.band_max_hz = 1900;
  const Correlation c = correlate(a, b, w, narrow);
  EXPECT_TRUE(c.pass) << c.summary;
  EXPECT_TRUE(c.rigid_counts_agree);
  EXPECT_TRUE(c.not_checked.empty());
  EXPECT_EQ(c.outside_band, std::vector<int>{5});
  EXPECT_NE(c.summary.find("1 lumped modes above the band"), std::string::npos) << c.summary;
  ASSERT_EQ(c.pairs.size(), 5u);
  for (const PairResult& r : c.pairs) {
    EXPECT_EQ(r.fe, r.lumped);
    EXPECT_NEAR(r.weighted_mac, 1.0, 1e-12);
    EXPECT_NEAR(r.mac, 1.0, 1e-12);
    EXPECT_NEAR(std::abs(r.cross_orthogonality), 1.0, 1e-12);
    EXPECT_EQ(r.delta, 0.0);
  }
  EXPECT_TRUE(c.unpaired_fe.empty());
  EXPECT_NEAR((c.weighted_mac - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // An FE set that reaches past 2000 Hz checks every mode.
  ModeSet longer = b;
  longer.frequencies_hz(6) = 2100;
  const Correlation all = correlate(a, longer, w);
  EXPECT_EQ(all.pairs.size(), 6u);
  EXPECT_TRUE(all.not_checked.empty());
  EXPECT_NEAR(c.comac.minCoeff(), 1.0, 1e-12);
}

TEST(Correlate, ARotatedRepeatedPairPassesAsASubspaceThoughEachMacIsLow) {
  const Eigen::MatrixXd w = weight(12);
  Eigen::VectorXd hz(4);
  hz << 300, 900, 900.5, 1500;
  const ModeSet a = random_set(hz, w, 2);
  ModeSet b = a;
  const double t = 40.0 * M_PI / 180.0;  // MAC of each vector with its partner: cos²40° = 0.59
  b.shapes.col(2) = std::cos(t) * a.shapes.col(2) + std::sin(t) * a.shapes.col(3);
  b.shapes.col(3) = -std::sin(t) * a.shapes.col(2) + std::cos(t) * a.shapes.col(3);
  CorrelationOptions o;
  o.band_max_hz = 1400;  // the FE modes reach 1500 / 1.03 Hz
  const Correlation c = correlate(a, b, w, o);
  EXPECT_TRUE(c.pass) << c.summary;
  ASSERT_EQ(c.clusters.size(), 1u);
  EXPECT_NEAR(c.clusters[0].principal_cosines.minCoeff(), 1.0, 1e-10);
  EXPECT_LT(c.pairs[1].weighted_mac, 0.9);
  EXPECT_NEAR(c.pairs[1].subspace_mac, 1.0, 1e-10);
}

TEST(Correlate, AShiftedFrequencyOrAMissingModeFailsWithAReason) {
  const Eigen::MatrixXd w = weight(14);
  Eigen::VectorXd hz(5);
  hz << 100, 250, 400, 800, 1200;
  const ModeSet a = random_set(hz, w, 3);
  ModeSet b = a;
  b.frequencies_hz(3) = 400 / 1.05;  // the lumped mode is 5 % above the FE one
  CorrelationOptions o;
  o.band_max_hz = 1100;  // the FE modes reach 1200 / 1.03 Hz
  Correlation c = correlate(a, b, w, o);
  EXPECT_FALSE(c.pass);
  EXPECT_FALSE(c.pairs[2].pass);
  EXPECT_EQ(c.pairs[2].reason, "frequency +5.00 % outside +/-3.0 %");
  EXPECT_TRUE(c.pairs[1].pass);
  // The FE set lacks the 250 Hz shape: that lumped mode finds no partner with a high MAC, and the
  // FE mode standing in its place is listed as unpaired.
  ModeSet d = a;
  d.shapes.col(2) = random_set(hz, w, 99).shapes.col(4);
  c = correlate(a, d, w, o);
  EXPECT_FALSE(c.pass);
  EXPECT_FALSE(c.pairs[1].pass);
  EXPECT_EQ(c.pairs[1].reason.rfind("no FE mode with weighted MAC >= 0.90", 0), 0u) << c.pairs[1].reason;
  ASSERT_EQ(c.unpaired_fe.size(), 1u);
  EXPECT_EQ(c.unpaired_fe[0], 1);
  // The failed mode is explained against the FE mode of largest weighted MAC, and a pair against
  // its partner; the unpaired FE mode has its nearest lumped mode too.
  Eigen::Index best = -1, nearest = -1;
  c.weighted_mac.row(1).maxCoeff(&best);
  c.weighted_mac.col(1).maxCoeff(&nearest);
  EXPECT_EQ(c.pairs[1].fe, -1);
  EXPECT_EQ(c.pairs[1].nearest_fe, static_cast<int>(best));
  EXPECT_EQ(c.pairs[0].nearest_fe, c.pairs[0].fe);
  ASSERT_EQ(c.unpaired_nearest_lumped.size(), 1u);
  EXPECT_EQ(c.unpaired_nearest_lumped[0], static_cast<int>(nearest));
}

TEST(Correlate, DisagreeingRigidBodyCountsFailTheVerdict) {
  const Eigen::MatrixXd w = weight(8);
  Eigen::VectorXd hz(3);
  hz << 100, 200, 300;
  const ModeSet a = random_set(hz, w, 4);
  ModeSet b = a;
  b.n_rigid = 2;
  const Correlation c = correlate(a, b, w);
  EXPECT_FALSE(c.rigid_counts_agree);
  EXPECT_FALSE(c.pass);
  EXPECT_NE(c.summary.find("rigid-body modes differ: lumped 1, FE 2"), std::string::npos);
}

TEST(Correlate, NoiseAtRoundOffAndTiedFrequenciesLeaveThePairingAndVerdictAlone) {
  const Eigen::MatrixXd w = weight(18);
  Eigen::VectorXd hz(7);
  hz << 120, 300, 700, 700, 1100, 1600, 2400;  // an exactly repeated pair
  const ModeSet a = random_set(hz, w, 7);
  CorrelationOptions o;
  o.band_max_hz = 2000;
  const Correlation reference = correlate(a, a, w, o);
  ASSERT_TRUE(reference.pass) << reference.summary;
  for (unsigned seed : {11u, 12u, 13u}) {
    std::srand(seed);
    ModeSet b = a;
    // 1e-12 relative noise on every shape entry, every sign flipped at random, and the tied
    // pair rotated inside its subspace by a random angle
    b.shapes += 1e-12 * b.shapes.cwiseAbs().maxCoeff() * Eigen::MatrixXd::Random(b.shapes.rows(), b.shapes.cols());
    for (int j = 0; j < b.shapes.cols(); ++j)
      if (std::rand() % 2) b.shapes.col(j) *= -1.0;
    const double t = 2.0 * M_PI * (std::rand() / double(RAND_MAX));
    const Eigen::VectorXd u = b.shapes.col(3), v = b.shapes.col(4);
    b.shapes.col(3) = std::cos(t) * u + std::sin(t) * v;
    b.shapes.col(4) = -std::sin(t) * u + std::cos(t) * v;
    // frequencies one unit in the last place apart
    for (int j = 1; j < b.frequencies_hz.size(); ++j)
      b.frequencies_hz(j) = std::nextafter(b.frequencies_hz(j), (j % 2) ? 1e300 : 0.0);
    const Correlation c = correlate(a, b, w, o);
    EXPECT_EQ(c.pass, reference.pass) << seed << ": " << c.summary;
    EXPECT_EQ(c.summary, reference.summary) << seed;
    ASSERT_EQ(c.pairs.size(), reference.pairs.size());
    for (std::size_t k = 0; k < c.pairs.size(); ++k) {
      EXPECT_EQ(c.pairs[k].pass, reference.pairs[k].pass) << seed << " pair " << k;
      const bool in_pair = c.pairs[k].cluster >= 0;
      if (!in_pair) EXPECT_EQ(c.pairs[k].fe, reference.pairs[k].fe) << seed << " pair " << k;
      if (!in_pair) EXPECT_NEAR(c.pairs[k].weighted_mac, 1.0, 1e-10);
      if (in_pair) EXPECT_NEAR(c.pairs[k].subspace_mac, 1.0, 1e-10);
      EXPECT_LT(std::abs(c.pairs[k].delta), 1e-14);
    }
    EXPECT_NEAR(c.comac.minCoeff(), 1.0, 1e-10);
  }
}

TEST(Correlate, DegenerateSetsAreRefusedWithAReasonNotANanVerdict) {
  const Eigen::MatrixXd w = weight(12);
  Eigen::VectorXd hz(3);
  hz << 200, 500, 900;
  const ModeSet a = random_set(hz, w, 3);
  ModeSet zero = a;
  zero.shapes.col(2).setZero();
  try {
    correlate(a, zero, w);
    ADD_FAILURE() << "a zero shape was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mode 3 of the FE set has a zero shape"), std::string::npos) << e.what();
  }
  ModeSet rigid_only = a;
  rigid_only.frequencies_hz.conservativeResize(1);
  rigid_only.shapes.conservativeResize(Eigen::NoChange, 1);
  try {
    correlate(rigid_only, a, w);
    ADD_FAILURE() << "a set without flexible modes was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the lumped set has no flexible modes"), std::string::npos) << e.what();
  }
  ModeSet nan = a;
  nan.shapes(0, 1) = NAN;
  EXPECT_THROW(correlate(a, nan, w), std::invalid_argument);
  Eigen::MatrixXd massless = w;
  massless.setZero();
  EXPECT_THROW(correlate(a, a, massless), std::invalid_argument);
}

}  // namespace
}  // namespace gearvib::compare
