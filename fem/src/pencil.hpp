#pragma once
// The pencil (K, M) of the solved coordinates (private header): assembled on one process into
// Eigen's sparse matrices, or under mpirun by every rank into its rows of PETSc matrices
// (row_assembly.hpp, slepc_eigensolver.hpp), so that no process holds the whole of K or M. The
// stages after the assembly see only its products, norms, gathers and residual sums.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "dof_map.hpp"
#include "rank_dofs.hpp"
#include "residual_sums.hpp"
#include "slepc_eigensolver.hpp"

namespace gearvib::fem {

class ShiftedFactor;

class Pencil {
 public:
  using SpMat = Eigen::SparseMatrix<double>;
  /// Assembles K and M of `dofs` on one process, or under mpirun each rank its rows of PETSc
  /// matrices set up for the shift `sigma`. Fills `s`'s body masses and, under mpirun, its split
  /// of rows and cells. Throws io::InputError naming the mesh for a cell folded at a quadrature
  /// point.
  Pencil(const Problem& problem, const DofMap& dofs, Solution& s);
  Pencil(const Problem& problem, const RankDofs& dofs, double sigma, Solution& s);

  int n() const { return n_; }
  /// Under mpirun, while the ranks hold K and M.
  bool distributed() const { return ranks_ != nullptr; }
  Eigen::MatrixXd stiffness_times(const Eigen::MatrixXd& x) const;
  Eigen::MatrixXd mass_times(const Eigen::MatrixXd& x) const;
  /// K (which = 0) or M (1) whole: rank 0's own on one process, gathered from the ranks under mpirun.
  SpMat gather(int which) const;
  /// K and M whole on rank 0 from here on (the dense solve); the ranks' copies are dropped.
  void gather_whole();
  /// M whole on rank 0 as well (the block and single-vector Lanczos' M-orthogonalisation).
  void gather_mass() { if (ranks_) M_ = ranks_->gather(1); }
  /// Rank 0's K and M (empty under mpirun but for what gather_whole()/gather_mass() brought).
  const SpMat& K() const { return K_; }
  const SpMat& M() const { return M_; }
  /// The ranks' PETSc copies under mpirun (their MUMPS factor and SLEPc's solver), else null.
  SlepcShiftInvert* ranks() const { return ranks_.get(); }
  /// The accuracy bounds' sums of the modes `phi` (residual_sums.hpp): over rank 0's rows on its
  /// threads, or each rank over its own under mpirun; `factor` solves the residuals.
  ResidualSums residual_sums(const Eigen::MatrixXd& phi, const ShiftedFactor& factor) const;
  /// Drops the ranks' copies (after the last solve that needs them; before the fit).
  void release() { ranks_.reset(); }
  double k_norm = 0.0, m_norm = 0.0;  ///< the 1-norms of K and M, for the residual check
  long long k_entries = 0;            ///< entries of K
  std::string detail;                 ///< under mpirun: the cells each rank assembled

 private:
  void keep_totals(const AssembledRows& a, Solution& s);

  const Problem& problem_;
  int n_ = 0;
  SpMat K_, M_;
  std::unique_ptr<SlepcShiftInvert> ranks_;
};

}  // namespace gearvib::fem
