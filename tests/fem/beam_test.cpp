// The FE model of slender solids against beam theory, its rigid-body modes, and its convergence
// under h- and p-refinement.
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>

#include "fem_test_support.hpp"
#include "gearvib/fem/model.hpp"

namespace gearvib::test {
namespace {

constexpr double kLength = 0.5, kRadius = 0.025;  // L/d = 10

fem::Solution solve_beam(double h, int order, bool clamped, int modes = 6, int curvature = 24) {
  fem::Problem p = free_problem(cylinder_mesh(kLength, kRadius, h, curvature), order, 900.0);
  if (clamped) {
    p.clamped = [](const Eigen::Vector3d& x) { return std::abs(x.x()) < 1e-9; };
    p.expected_rigid = 0;
  }
  fem::SolveOptions o;
  o.modes = modes;
  fem::Solution s = fem::solve(p, o);
  double seconds = 0.0;
  for (const auto& c : s.costs) seconds += c.seconds;
  std::printf("beam h = %g, P%d, curvature %d: %d dofs, %.2f s\n", h, order, curvature, s.n_dofs, seconds);
  return s;
}

double relative(double a, double b) { return std::abs(a - b) / b; }

TEST(FemBeam, FreeFreeBendingAndTorsionMatchTimoshenkoAndSaintVenantAsTheMeshIsRefined) {
  const Eigen::VectorXd beam = timoshenko_bending_hz(kLength, kRadius, steel(), /*clamped=*/false);
  const double g = steel().youngs_modulus / (2.0 * (1.0 + steel().poisson_ratio));
  const double torsion = std::sqrt(g / steel().density) / (2.0 * kLength);  // exact for a circle
  // Facets of a coarse round section lose area and inertia: the tolerance shrinks with h.
  double previous_error = 1.0;
  for (const auto& [h, curvature, tolerance] :
       {std::tuple{2.0 * kRadius, 12, 0.03}, std::tuple{kRadius, 18, 0.01}}) {
    const fem::Solution s = solve_beam(h, 2, false, 8, curvature);
    ASSERT_EQ(s.status, gearvib::Status::success) << s.message;
    ASSERT_EQ(s.n_rigid, 6);
    const auto f = s.frequencies_hz.segment(6, s.n_modes() - 6);
    // First and second bending come in x-y / x-z pairs.
    EXPECT_LT(relative(f(1), f(0)), 2e-3);
    const double error1 = relative(0.5 * (f(0) + f(1)), beam(0));
    const double error2 = relative(0.5 * (f(2) + f(3)), beam(1));
    double torsion_error = 1.0;
    for (int k = 0; k < f.size(); ++k) torsion_error = std::min(torsion_error, relative(f(k), torsion));
    EXPECT_LT(error1, previous_error) << "h = " << h;
    std::printf("  bending %.5g / %.5g Hz (error %.2e, %.2e), torsion error %.2e\n", f(0), f(2), error1, error2, torsion_error);
    EXPECT_LT(error1, tolerance) << "h = " << h << ": " << f(0) << " Hz against " << beam(0);
    EXPECT_LT(error2, tolerance) << "h = " << h << ": " << f(2) << " Hz against " << beam(1);
    EXPECT_LT(torsion_error, tolerance) << "h = " << h;
    previous_error = error1;
  }
}

TEST(FemBeam, CantileverBendingMatchesTimoshenkoAndTheErrorShrinksWithRefinement) {
  const Eigen::VectorXd beam = timoshenko_bending_hz(kLength, kRadius, steel(), /*clamped=*/true);
  // The solid's clamped face also stops warping and lateral contraction, which the beam's
  // clamp does not: the tolerance shrinks with h towards that 3-D offset, not to zero.
  for (const auto& [h, curvature, tolerance] :
       {std::tuple{2.0 * kRadius, 12, 0.03}, std::tuple{kRadius, 18, 0.01}}) {
    const fem::Solution s = solve_beam(h, 2, true, 4, curvature);
    ASSERT_EQ(s.status, gearvib::Status::success) << s.message;
    EXPECT_EQ(s.n_rigid, 0);
    const double error = relative(0.5 * (s.frequencies_hz(0) + s.frequencies_hz(1)), beam(0));
    EXPECT_LT(error, tolerance) << "h = " << h << ": " << s.frequencies_hz(0) << " Hz against " << beam(0);
  }
}

TEST(FemBeam, AFreeBodyHasSixRigidBodyModesAtZeroFoundByLanczosOrDeflated) {
  const fem::Problem p = free_problem(cylinder_mesh(kLength, kRadius, 2.0 * kRadius, 12), 2, 900.0);
  fem::SolveOptions o;
  o.modes = 6;
  o.deflate_rigid_bodies = false;  // Lanczos must find the six rigid modes itself
  const fem::Solution found = fem::solve(p, o);
  ASSERT_EQ(found.status, gearvib::Status::success) << found.message;
  EXPECT_FALSE(found.rigid_deflated);
  EXPECT_EQ(found.n_rigid, 6);
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(found.eigenvalues(k)), 1e-6 * found.eigenvalues(6)) << k;
  EXPECT_GT(found.eigenvalues(6), 1e4);
  EXPECT_LT(found.max_residual, 1e-10);
  EXPECT_LT(found.orthogonality, 1e-10);
  o.deflate_rigid_bodies = true;
  const fem::Solution deflated = fem::solve(p, o);
  ASSERT_EQ(deflated.status, gearvib::Status::success) << deflated.message;
  EXPECT_TRUE(deflated.rigid_deflated);
  EXPECT_LT(deflated.rigid_residual, 1e-12);
  EXPECT_EQ(deflated.n_rigid, 6);
  EXPECT_LT(deflated.orthogonality, 1e-10);
  for (int k = 6; k < 12; ++k) EXPECT_NEAR(deflated.frequencies_hz(k), found.frequencies_hz(k), 1e-8 * found.frequencies_hz(k)) << k;
}

TEST(FemBeam, FrequenciesFallAsTheOrderRisesOnTheSameMeshAndAsTheMeshIsRefined) {
  // P1 ⊂ P2 on one mesh: by the min-max principle every eigenvalue can only fall.
  const fem::Solution p1 = solve_beam(2.0 * kRadius, 1, false, 6, 12);
  const fem::Solution p2 = solve_beam(2.0 * kRadius, 2, false, 6, 12);
  const fem::Solution p1_fine = solve_beam(0.5 * kRadius, 1, false, 6, 24);
  ASSERT_EQ(p1.status, gearvib::Status::success);
  ASSERT_EQ(p2.status, gearvib::Status::success);
  ASSERT_EQ(p1_fine.status, gearvib::Status::success);
  const Eigen::VectorXd beam = timoshenko_bending_hz(kLength, kRadius, steel(), false);
  for (int k = 6; k < 10; ++k) EXPECT_LT(p2.frequencies_hz(k), p1.frequencies_hz(k)) << k;
  EXPECT_LT(p1_fine.frequencies_hz(6), p1.frequencies_hz(6));
  // P1 tetrahedra lock in bending: coarse P1 is far off, refinement and P2 close in.
  EXPECT_GT(relative(p1.frequencies_hz(6), beam(0)), relative(p1_fine.frequencies_hz(6), beam(0)));
  EXPECT_GT(relative(p1_fine.frequencies_hz(6), beam(0)), relative(p2.frequencies_hz(6), beam(0)));
}

}  // namespace
}  // namespace gearvib::test
