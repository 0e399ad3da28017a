// Spectra's single-vector shift-invert Lanczos on the factor of K − σM (eigensolvers.hpp).
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include "eigensolvers.hpp"

namespace gearvib::fem {

namespace {

/// y = (K − σM)⁻¹ x with the factor computed once outside (Spectra's shift-invert op), with the
/// M-orthonormal columns of `rigid` (m_rigid = M rigid) deflated: y = (I − r m_rᵀ)(K − σM)⁻¹ x.
class ShiftInvert {
 public:
  using Scalar = double;
  ShiftInvert(const ShiftedFactor& factor, Eigen::Index n, const IterationPlan& plan,
              const std::function<void(const std::string&)>& say)
      : factor_(factor), n_(n), plan_(plan), say_(say) {}
  Eigen::Index rows() const { return n_; }
  Eigen::Index cols() const { return n_; }
  void set_shift(const Scalar&) {}
  void perform_op(const Scalar* x, Scalar* y) const {
    Eigen::Map<const Eigen::VectorXd> in(x, n_);
    Eigen::Map<Eigen::VectorXd> out(y, n_);
    out = factor_.solve(in);
    if (plan_.rigid.cols() > 0) out.noalias() -= plan_.rigid * (plan_.m_rigid.transpose() * out);
    if (++count_ % 50 == 0 && say_) say_("lanczos: " + std::to_string(count_) + " solves");
  }
  int count() const { return count_; }

 private:
  const ShiftedFactor& factor_;
  Eigen::Index n_;
  const IterationPlan& plan_;
  const std::function<void(const std::string&)>& say_;
  mutable int count_ = 0;
};

}  // namespace

RitzPairs spectra_lanczos(const ShiftedFactor& factor, const Eigen::SparseMatrix<double>& m, double sigma, const IterationPlan& plan,
                          const std::function<void(const std::string&)>& say) {
  RitzPairs out;
  out.solver = "Spectra 1.0.1 shift-invert Lanczos + " + factor.name();
  ShiftInvert op(factor, m.rows(), plan, say);
  Spectra::SparseSymMatProd<double> mass_op(m);
  Spectra::SymGEigsShiftSolver<ShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert> eigs(
      op, mass_op, plan.nev, plan.ncv, sigma);
  eigs.init();
  out.n_converged =
      static_cast<int>(eigs.compute(Spectra::SortRule::LargestMagn, 1000, kLanczosTolerance, Spectra::SortRule::SmallestAlge));
  out.n_solves = op.count();
  if (eigs.info() != Spectra::CompInfo::Successful || out.n_converged < plan.nev) {
    out.status = EigenStatus::not_converged;
    out.message = "the Lanczos iteration converged " + std::to_string(out.n_converged) + " of " + std::to_string(plan.nev) +
                  " modes in " + std::to_string(eigs.num_iterations()) + " restarts";
    return out;
  }
  out.status = EigenStatus::converged;
  out.lambda = eigs.eigenvalues();
  out.vectors = eigs.eigenvectors();
  out.detail = std::to_string(op.count()) + " solves, " + std::to_string(eigs.num_iterations()) + " restarts";
  return out;
}

}  // namespace gearvib::fem
