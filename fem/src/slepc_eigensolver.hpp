#pragma once
// SLEPc Krylov–Schur with a MUMPS Cholesky factor of K − σM (private header): on one process,
// or under mpirun with MUMPS on every rank (gearvib/fem/mpi.hpp). PETSc, SLEPc and MPI are
// started on the first use, so that a run with the other eigensolvers never initializes them.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "assembled_rows.hpp"
#include "residual_sums.hpp"

namespace gearvib::fem {

/// The converged modes of SlepcShiftInvert::eigenpairs(), ascending.
struct SlepcResult {
  Eigen::VectorXd lambda;   ///< rad²/s²
  Eigen::MatrixXd vectors;  ///< M-orthonormal columns
  int n_converged = 0;      ///< pairs SLEPc converged (it may converge more than asked)
  int n_restarts = 0;       ///< Krylov–Schur restarts (EPSGetIterationNumber)
  int n_solves = 0;         ///< applications of the factor during the iteration
  bool converged = false;
  std::string reason;       ///< why not, when not
};

/// K x = λ M x by SLEPc's Krylov–Schur (EPS_GHEP, EPS_TARGET_MAGNITUDE at σ) with shift-invert:
/// the spectral transformation's KSP is preonly + Cholesky with MUMPS, set on the objects
/// themselves, not through the options database (deal.II 9.4's wrappers would force an absolute
/// convergence test on θ = 1/(λ − σ), docs/fem.md; this calls EPSSolve with a relative one).
/// K and M: symmetric, both triangles stored.
class SlepcShiftInvert {
 public:
  /// From K and M on one process.
  SlepcShiftInvert(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M, double sigma);
  /// Under mpirun: K and M assembled by the ranks, each its own rows [firsts[r], firsts[r + 1])
  /// (assembled_rows.hpp; rank 0 sends the split to the others). On rank 0 `assemble(first,
  /// count)` returns its own rows, as receive_and_assemble() does on the others; the totals are
  /// the caller's to keep.
  SlepcShiftInvert(std::vector<int> firsts, double sigma, const std::function<AssembledRows(int first, int count)>& assemble);
  ~SlepcShiftInvert();
  SlepcShiftInvert(const SlepcShiftInvert&) = delete;
  SlepcShiftInvert& operator=(const SlepcShiftInvert&) = delete;

  /// Factors K − σM. False, with `error` set, when PETSc or MUMPS fails or when the factor's
  /// inertia shows K − σM is not positive definite (σ above an eigenvalue, or a negative stiffness);
  /// `indefinite` then tells the second from MUMPS stopping for its own reasons (INFOG(1) < 0:
  /// memory, an option this build lacks), which `error` names with its code.
  bool factor(std::string& error, bool& indefinite);
  /// The `nev` eigenvalues nearest σ above it (ncv basis vectors; relative convergence test at
  /// `tolerance` on θ). With `rigid` (M-orthonormal exact eigenvectors of λ = 0), those are
  /// deflated from the iteration (EPSSetDeflationSpace) and not returned.
  SlepcResult eigenpairs(int nev, int ncv, double tolerance, const Eigen::MatrixXd* rigid);
  /// Entries of the MUMPS factor over all ranks (its fill; INFOG(29)), after factor().
  double factor_entries() const;
  /// (K − σM)⁻¹ b with the factor (KSPMatSolve: MUMPS solves the block at once).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;
  /// The accuracy bounds' sums of the modes `phi` (rank 0's; with no rows, those kept on the
  /// ranks, rank_modes.hpp), each rank over its rows of K and M (residual_sums.hpp), added on
  /// rank 0.
  ResidualSums residual_sums(const Eigen::MatrixXd& phi) const;
  /// K x on rank 0, each rank over its rows of the PETSc matrix: the products of an MPI run,
  /// whose rank 0 holds no K.
  Eigen::MatrixXd stiffness_times(const Eigen::MatrixXd& x) const;
  /// M x, the same way.
  Eigen::MatrixXd mass_times(const Eigen::MatrixXd& x) const;
  /// K (which = 0) or M (1) whole on rank 0, from the ranks' rows (an empty matrix elsewhere):
  /// for the solvers that need it there (dense, block and single-vector Lanczos' M).
  Eigen::SparseMatrix<double> gather(int which) const;
  /// "SLEPc 3.18.2 Krylov-Schur shift-invert + " and factor_description().
  static std::string description();
  /// "MUMPS Cholesky (PETSc 3.18.5)", and " on K MPI ranks" under mpirun.
  static std::string factor_description();

  struct Impl;  // the PETSc objects and collective calls, shared with run_worker_command()

 private:
  Eigen::MatrixXd times(int which, const Eigen::MatrixXd& x) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gearvib::fem
