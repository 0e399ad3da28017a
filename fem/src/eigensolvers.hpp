#pragma once
// The eigensolvers of the FE solve (private header), each on the one factor of A = K − σM and
// each returning the same RitzPairs: Spectra's single-vector shift-invert Lanczos
// (spectra_lanczos.cpp), the thick-restart block Lanczos (block_lanczos.hpp), SLEPc's
// Krylov–Schur (slepc_eigensolver.cpp); and the dense solve of a small pencil. eigensolve.cpp
// plans the iteration (the modes to iterate for, the rigid-body modes to deflate) and chooses.
#include <functional>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "shifted_factor.hpp"
#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

struct SolvedCoordinates;
class Pencil;

enum class EigenStatus {
  converged,      ///< every wanted pair converged
  not_converged,  ///< the iteration ended with fewer (`message` says how many)
  failed          ///< the solver stopped (`message` says why)
};

/// Eigenpairs of K x = λ M x, ascending, M-orthonormal columns.
struct RitzPairs {
  Eigen::VectorXd lambda;   ///< rad²/s²
  Eigen::MatrixXd vectors;
  EigenStatus status = EigenStatus::failed;
  int n_converged = 0;      ///< of the wanted pairs
  int n_solves = 0;         ///< right-hand sides solved with the factor
  std::string solver;       ///< what solved them, for Solution::solver
  std::string detail;       ///< solves, blocks and restarts, for the progress line
  std::string message;      ///< why not converged or failed
};

/// Convergence test of the iterative solvers: residual of each Ritz pair below this times its
/// Ritz value.
constexpr double kLanczosTolerance = 1e-10;

/// What an iteration is set for: `nev` pairs on a basis of `ncv`; for free elastic bodies their
/// rigid-body modes `rigid` (M-orthonormal, m_rigid = M rigid) deflated from the operator.
struct IterationPlan {
  int nev = 0, ncv = 0;
  Eigen::MatrixXd rigid, m_rigid;
};
/// The plan of a problem's iteration; fills `s`'s n_requested, n_asked, rigid_deflated and
/// rigid_residual. `rigid_motions` gives the free bodies' rigid-body motions on the solved
/// coordinates (called only when they are deflated).
IterationPlan plan_iteration(const Problem& problem, const SolvedCoordinates& dofs, const std::function<Eigen::MatrixXd()>& rigid_motions,
                             const Pencil& pencil, const SolveOptions& options, Solution& s);

/// Every mode of a small pencil held whole (Eigen's generalized self-adjoint solver).
RitzPairs dense_modes(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m);
/// Spectra 1.0.1's shift-invert Lanczos on (K − σM)⁻¹M with `factor`, deflated by the plan's
/// rigid-body modes; `say` receives progress lines.
RitzPairs spectra_lanczos(const ShiftedFactor& factor, const Eigen::SparseMatrix<double>& m, double sigma, const IterationPlan& plan,
                          const std::function<void(const std::string&)>& say);
/// The iterative solve `solver` on `factor` (block Lanczos, falling back to Spectra's when its
/// basis rounds too coarsely; Spectra's; or SLEPc's on MUMPS's factor), with the deflated
/// rigid-body modes put first, exactly 0. `options` gives the block size.
RitzPairs iterate(SolveOptions::Eigensolver solver, const ShiftedFactor& factor, Pencil& pencil, double sigma, const IterationPlan& plan,
                  const SolveOptions& options, const std::function<void(const std::string&)>& say);

}  // namespace gearvib::fem
