// The SLEPc eigensolver (Krylov–Schur on a MUMPS Cholesky factor) against the default block
// Lanczos on a CHOLMOD factor: the same pencils, two independent factorizations and iterations.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "fem_test_support.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace gearvib {
namespace {

using Eigensolver = fem::SolveOptions::Eigensolver;

const std::string kScenes = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";

fem::SolveOptions with(Eigensolver e, int modes) {
  fem::SolveOptions o;
  o.modes = modes;
  o.eigensolver = e;
  return o;
}

/// Frequencies to 1e-8 relative, fitted shapes to MAC > 0.999999 (the "identical" of docs/scale.md), the
/// SLEPc solve healthy by its own checks and bounds, and where its solver is named.
void expect_same_modes(const fem::Solution& block, const fem::Solution& slepc) {
  ASSERT_EQ(block.status, Status::success) << block.message;
  ASSERT_EQ(slepc.status, Status::success) << slepc.message;
  EXPECT_NE(slepc.solver.find("SLEPc"), std::string::npos) << slepc.solver;
  EXPECT_NE(slepc.solver.find("MUMPS"), std::string::npos) << slepc.solver;
  ASSERT_EQ(slepc.n_rigid, block.n_rigid);
  ASSERT_GE(slepc.n_modes(), block.n_asked + block.n_rigid);
  const int n = std::min(block.n_modes(), slepc.n_modes());
  for (int j = block.n_rigid; j < n; ++j) {
    EXPECT_NEAR(slepc.frequencies_hz(j), block.frequencies_hz(j), 1e-8 * block.frequencies_hz(j)) << "mode " << j + 1;
    if (block.fitted.rows() > 0) {
      EXPECT_GT(compare::mac(slepc.fitted.col(j), block.fitted.col(j))(0, 0), 0.999999) << "mode " << j + 1;
    }
  }
  EXPECT_GE(slepc.min_digits, 6.0);
  EXPECT_LE(slepc.orthogonality, 1e-8);
}

TEST(SlepcEigensolver, GivesTheBlockLanczosModesOfTheSpurPair) {
  // n = 1: two bodies on reference nodes, a mesh spring, bearings; its 6 rigid-body modes are
  // found by the iteration, not deflated
  lumped::Scene scene = io::read_scene(kScenes + "n1_spur_pair.toml");
  scene.fem.order = 1;  // P1: the pencil's kind is the same, and the sanitizer job stays short
  const fem::Solution block = fem::solve_scene(scene, "n1", with(Eigensolver::block, 20), {}).solution;
  const fem::Solution slepc = fem::solve_scene(scene, "n1", with(Eigensolver::slepc, 20), {}).solution;
  expect_same_modes(block, slepc);
  EXPECT_FALSE(slepc.rigid_deflated);
  EXPECT_LT(slepc.max_residual, 1e-10);
}

TEST(SlepcEigensolver, DeflatesTheRigidModesOfAFreeTubeLikeTheBlockLanczos) {
  // a free body: the 6 rigid-body modes are deflated from both iterations and reported exactly
  const fem::Problem problem = test::free_problem(test::tube_mesh(0.3, 0.03, 0.015, 0.012, 16, 1), 1, 2000.0);
  const fem::Solution block = fem::solve(problem, with(Eigensolver::block, 12));
  const fem::Solution slepc = fem::solve(problem, with(Eigensolver::slepc, 12));
  EXPECT_TRUE(slepc.rigid_deflated);
  EXPECT_EQ(slepc.n_rigid, 6);
  expect_same_modes(block, slepc);
}

TEST(SlepcEigensolver, AShiftOnTheRigidModesFailsWithTheMessageOfTheOtherSolvers) {
  // σ = −1e-6 next to the rigid-body eigenvalue 0: K − σM is singular to working precision,
  // which MUMPS shows by negative pivots (its factor's inertia) and CHOLMOD by failing
  fem::Problem problem = test::free_problem(test::tube_mesh(0.3, 0.03, 0.015, 0.012, 16, 1), 1, 2000.0);
  fem::SolveOptions o = with(Eigensolver::slepc, 6);
  o.deflate_rigid_bodies = false;
  o.shift = -1e-6;
  const fem::Solution s = fem::solve(problem, o);
  EXPECT_EQ(s.status, Status::failed);
  EXPECT_NE(s.message.find("singular to working precision; the default shift here is"), std::string::npos) << s.message;
}

TEST(SlepcEigensolver, IsNamedByTheProgramsSpelling) {
  EXPECT_EQ(fem::eigensolver_from_name("slepc"), Eigensolver::slepc);
  EXPECT_EQ(fem::eigensolver_from_name("block"), Eigensolver::block);
  EXPECT_EQ(fem::eigensolver_from_name("lanczos"), Eigensolver::lanczos);
  try {
    fem::eigensolver_from_name("arpack");
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--eigensolver arpack: must be block, lanczos or slepc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gearvib
