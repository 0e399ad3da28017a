// pair_modes(): pairing by shape alone, as correlate() pairs.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/compare/correlate.hpp"

namespace gearvib::compare {
namespace {

ModeSet unit_modes(int n, const std::vector<int>& order, const std::vector<double>& hz) {
  ModeSet s;
  s.shapes = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(order.size()));
  s.frequencies_hz.resize(static_cast<Eigen::Index>(order.size()));
  for (std::size_t k = 0; k < order.size(); ++k) {
    s.shapes(order[k], static_cast<Eigen::Index>(k)) = 1.0;
    s.frequencies_hz(static_cast<Eigen::Index>(k)) = hz[k];
  }
  return s;
}

TEST(PairModes, FindsAPermutationByShapeWhateverTheFrequencies) {
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(4, 4);
  const ModeSet a = unit_modes(4, {0, 1, 2, 3}, {10, 20, 30, 40});
  const ModeSet b = unit_modes(4, {2, 0, 3, 1}, {11, 25, 39, 44});  // b's mode k has shape order[k]
  const ModePairing p = pair_modes(a, b, w);
  EXPECT_EQ(p.partner, (std::vector<int>{1, 3, 0, 2}));
  for (double m : p.mac) EXPECT_NEAR(m, 1.0, 1e-12);
}

TEST(PairModes, LeavesAModeBelowTheFloorWithoutPartnerButReportsItsBestMac) {
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(3, 3);
  const ModeSet a = unit_modes(3, {0, 1}, {10, 20});
  ModeSet b = unit_modes(3, {0, 2}, {10, 21});
  b.shapes(1, 1) = 0.5;  // b's second mode: (0, 0.5, 1), MAC 0.2 with a's second
  const ModePairing p = pair_modes(a, b, w, {0.9, 0.02});
  EXPECT_EQ(p.partner[0], 0);
  EXPECT_EQ(p.partner[1], -1);
  EXPECT_NEAR(p.mac[1], 0.25 / 1.25, 1e-12);
}

TEST(PairModes, AgreesWithCorrelateWhereBothApply) {
  // A rotated repeated pair (a cluster) and a single mode, on 5 coordinates.
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(5, 5);
  const ModeSet a = unit_modes(5, {0, 1, 2}, {100, 100.5, 300});
  ModeSet b = unit_modes(5, {0, 1, 2, 3}, {100, 100.5, 300, 500});  // a fourth FE mode, so 300 Hz is reached
  const double c = std::cos(0.7), s = std::sin(0.7);
  b.shapes.col(0) << c, s, 0, 0, 0;
  b.shapes.col(1) << -s, c, 0, 0, 0;
  const Correlation corr = correlate(a, b, w);
  ASSERT_TRUE(corr.not_checked.empty());
  const ModePairing p = pair_modes(a, b, w);
  ASSERT_EQ(corr.pairs.size(), p.partner.size());
  for (std::size_t i = 0; i < p.partner.size(); ++i) {
    EXPECT_EQ(p.partner[i], corr.pairs[i].fe);
    EXPECT_TRUE(corr.pairs[i].pass);
  }
  EXPECT_NEAR(p.mac[0], 1.0, 1e-12);  // the cluster is matched as a subspace
}

TEST(PairModes, RefusesSetsOnDifferentCoordinates) {
  const ModeSet a = unit_modes(3, {0}, {1}), b = unit_modes(4, {0}, {1});
  EXPECT_THROW(pair_modes(a, b, Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace gearvib::compare
