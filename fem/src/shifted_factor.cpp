// The factors of A = K − σM behind one interface (shifted_factor.hpp).
#include "shifted_factor.hpp"

#include <Eigen/CholmodSupport>

#include "pencil.hpp"
#include "slepc_eigensolver.hpp"

namespace gearvib::fem {

namespace {

class DenseFactor final : public ShiftedFactor {
 public:
  explicit DenseFactor(const Eigen::MatrixXd& a) : ldlt_(a) {}
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const override { return ldlt_.solve(b); }
  std::string name() const override { return "Eigen dense LDLT"; }

 private:
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

/// CHOLMOD's supernodal Cholesky factor, with the count of the values it stores.
class CholmodLLT : public Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
 public:
  /// Values stored in the supernodes of L (cholmod_factor::xsize: its dense blocks, zeros of
  /// the supernodal amalgamation included, as MUMPS's INFOG(29) counts its fronts).
  double stored_entries() const { return m_cholmodFactor ? static_cast<double>(m_cholmodFactor->xsize) : 0.0; }
};

class CholmodFactor final : public ShiftedFactor {
 public:
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const override { return llt.solve(b); }
  double stored_entries() const override { return llt.stored_entries(); }
  std::string name() const override { return "CHOLMOD supernodal Cholesky"; }
  CholmodLLT llt;
};

/// MUMPS's factor in the SLEPc object of the ranks (under mpirun) or of its own PETSc copy.
class MumpsFactor final : public ShiftedFactor {
 public:
  MumpsFactor(SlepcShiftInvert& slepc, std::unique_ptr<SlepcShiftInvert> own) : slepc_(slepc), own_(std::move(own)) {}
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const override { return slepc_.solve(b); }
  double stored_entries() const override { return slepc_.factor_entries(); }
  std::string name() const override { return SlepcShiftInvert::factor_description(); }
  SlepcShiftInvert* slepc() const override { return &slepc_; }

 private:
  SlepcShiftInvert& slepc_;
  std::unique_ptr<SlepcShiftInvert> own_;
};

}  // namespace

std::unique_ptr<ShiftedFactor> dense_factor(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m, double sigma) {
  return std::make_unique<DenseFactor>(k - sigma * m);
}

std::unique_ptr<ShiftedFactor> cholmod_factor(const Pencil& pencil, double sigma, FactorFailure& failure) {
  auto factor = std::make_unique<CholmodFactor>();
  {
    Eigen::SparseMatrix<double> shifted = pencil.K() - sigma * pencil.M();
    factor->llt.compute(shifted);
  }
  failure = factor->llt.info() == Eigen::Success ? FactorFailure::none : FactorFailure::indefinite;
  if (failure != FactorFailure::none) return nullptr;
  return factor;
}

std::unique_ptr<ShiftedFactor> mumps_factor(Pencil& pencil, double sigma, FactorFailure& failure, std::string& why) {
  std::unique_ptr<SlepcShiftInvert> own;
  if (!pencil.ranks()) own = std::make_unique<SlepcShiftInvert>(pencil.K(), pencil.M(), sigma);
  SlepcShiftInvert& slepc = pencil.ranks() ? *pencil.ranks() : *own;
  bool indefinite = true;
  if (!slepc.factor(why, indefinite)) {
    failure = indefinite ? FactorFailure::indefinite : FactorFailure::other;
    return nullptr;
  }
  failure = FactorFailure::none;
  return std::make_unique<MumpsFactor>(slepc, std::move(own));
}

}  // namespace gearvib::fem
