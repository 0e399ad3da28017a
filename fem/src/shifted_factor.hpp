#pragma once
// One interface to the factor of A = K − σM that every stage after the eigen-solve shares
// (private header): the dense LDLT of a small problem, CHOLMOD's supernodal Cholesky on one
// process, MUMPS's Cholesky through PETSc (on one process for SLEPc, on every rank under
// mpirun). The solve chooses it once (model.cpp); the eigensolvers, the accuracy bounds and the
// condensation only call solve().
#include <memory>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace gearvib::fem {

class Pencil;
class SlepcShiftInvert;

class ShiftedFactor {
 public:
  virtual ~ShiftedFactor() = default;
  /// A⁻¹ B for a dense block B of right-hand sides (one pass over the factor for the block).
  virtual Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const = 0;
  /// Values the factor stores (its fill: CHOLMOD's supernodes or MUMPS's INFOG(29); 0 dense).
  virtual double stored_entries() const { return 0.0; }
  /// "CHOLMOD supernodal Cholesky", "MUMPS Cholesky (PETSc 3.18.5)"…, for Solution::solver.
  virtual std::string name() const = 0;
  /// MUMPS's factor: the SLEPc object that holds it, for SLEPc's Krylov–Schur; else null.
  virtual SlepcShiftInvert* slepc() const { return nullptr; }
};

/// Why a factorization gave no factor.
enum class FactorFailure {
  none,
  indefinite,  ///< A is not positive definite (σ above an eigenvalue, a negative stiffness)
  other        ///< the factoring code stopped for its own reasons (memory, an option; `why` says)
};

/// The dense LDLT of A from K and M held whole (the dense solve's pencil).
std::unique_ptr<ShiftedFactor> dense_factor(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m, double sigma);
/// CHOLMOD's supernodal LLT of A on one process; null with `failure` set when it fails.
std::unique_ptr<ShiftedFactor> cholmod_factor(const Pencil& pencil, double sigma, FactorFailure& failure);
/// MUMPS's Cholesky of A: on the ranks' rows of `pencil` under mpirun, else of a PETSc copy of
/// its K and M; null with `failure` and `why` set when it fails.
std::unique_ptr<ShiftedFactor> mumps_factor(Pencil& pencil, double sigma, FactorFailure& failure, std::string& why);

}  // namespace gearvib::fem
