// Richardson extrapolation: exact on f∞ + C h^p, the observed order, and the fall-back.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/compare/richardson.hpp"

namespace gearvib::compare {
namespace {

TEST(Richardson, RecoversTheLimitAndOrderOfAPowerLaw) {
  for (const double p : {1.0, 2.0, 4.0}) {
    const double h[3] = {0.02, 0.014, 0.01};
    double f[3];
    for (int k = 0; k < 3; ++k) f[k] = 850.0 + 3e4 * std::pow(h[k], p);
    const Extrapolation e = richardson(h, f, 2.0);
    EXPECT_TRUE(e.observed);
    EXPECT_NEAR(e.order, p, 1e-9) << p;
    EXPECT_NEAR(e.limit, 850.0, 1e-9) << p;
    // the uncertainty is the spread to the order-2 extrapolation of the two finest: 0 at p = 2,
    // and then exactly the order-2 limit's own error
    const double hp2 = 0.014 * 0.014, hp3 = 1e-4;
    const double limit_2 = f[2] + (f[2] - f[1]) * hp3 / (hp2 - hp3);
    EXPECT_NEAR(e.uncertainty, std::abs(850.0 - limit_2), 1e-9) << p;
    if (p == 2.0) EXPECT_LT(e.uncertainty, 1e-9);
  }
}

TEST(Richardson, FallsBackToTheAssumedOrderWhenTheValuesAreNotMonotone) {
  const double h[3] = {0.02, 0.014, 0.01};
  const double f[3] = {851.0, 850.2, 850.5};
  const Extrapolation e = richardson(h, f, 2.0);
  EXPECT_FALSE(e.observed);
  EXPECT_EQ(e.order, 2.0);
  // Two finest with p = 2: f3 + (f3 − f2) h3² / (h2² − h3²).
  EXPECT_NEAR(e.limit, 850.5 + 0.3 * 1e-4 / (0.014 * 0.014 - 1e-4), 1e-9);
  EXPECT_NEAR(e.uncertainty, 0.3 * 1e-4 / (0.014 * 0.014 - 1e-4), 1e-9);  // the step itself
}

}  // namespace
}  // namespace gearvib::compare
