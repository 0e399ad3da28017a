// The Hungarian assignment against brute force on small random matrices.
#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "gearvib/compare/assignment.hpp"

namespace gearvib::compare {
namespace {

double total(const Eigen::MatrixXd& c, const std::vector<int>& a) {
  double t = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) t += c(static_cast<Eigen::Index>(i), a[i]);
  return t;
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 6, m = n + (trial / 6) % 3;
    Eigen::MatrixXd c(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) c(i, j) = trial % 5 == 0 ? std::floor(4 * unit(rng)) : unit(rng);  // ties too
    const auto a = min_cost_assignment(c);
    std::vector<int> cols(m);
    std::iota(cols.begin(), cols.end(), 0);
    double best = 1e300;
    do {
      best = std::min(best, total(c, std::vector<int>(cols.begin(), cols.begin() + n)));
    } while (std::next_permutation(cols.begin(), cols.end()));
    EXPECT_NEAR(total(c, a), best, 1e-12) << "trial " << trial;
    std::vector<int> sorted = a;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());  // one column per row
  }
}

TEST(Assignment, RejectsMoreRowsThanColumns) {
  EXPECT_THROW(min_cost_assignment(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace gearvib::compare
