#include "gearvib/compare/subspace.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace gearvib::compare {

namespace {

/// An orthonormal basis, in the W inner product, of the column space of A: L^T A = Q R.
Eigen::MatrixXd orthonormal_basis(const Eigen::MatrixXd& A, const Eigen::MatrixXd& LT) {
  const Eigen::MatrixXd scaled = LT * A;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  qr.setThreshold(1e-10);
  if (qr.rank() < A.cols()) throw std::invalid_argument("principal_cosines: a mode set is rank-deficient");
  return Eigen::MatrixXd(qr.householderQ()).leftCols(A.cols());
}

}  // namespace

Eigen::VectorXd principal_cosines(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W) {
  if (A.rows() != B.rows() || W.rows() != A.rows() || W.cols() != A.rows())
    throw std::invalid_argument("principal_cosines: sizes disagree");
  const Eigen::LLT<Eigen::MatrixXd> llt(W);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("principal_cosines: W is not positive definite");
  const Eigen::MatrixXd LT = llt.matrixU();  // W = Uᵀ U, so xᵀWy = (Ux)ᵀ(Uy)
  const Eigen::MatrixXd QA = orthonormal_basis(A, LT), QB = orthonormal_basis(B, LT);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(QA.transpose() * QB);
  return svd.singularValues().cwiseMin(1.0);
}

Eigen::MatrixXd cross_orthogonality(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W) {
  return A.transpose() * W * B;
}

Eigen::VectorXd comac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) throw std::invalid_argument("comac: sizes disagree");
  Eigen::VectorXd c(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const double cross = (A.row(i).cwiseAbs().cwiseProduct(B.row(i).cwiseAbs())).sum();
    const double denominator = A.row(i).squaredNorm() * B.row(i).squaredNorm();
    c(i) = denominator > 0.0 ? cross * cross / denominator : (A.row(i).squaredNorm() + B.row(i).squaredNorm() == 0.0 ? 1.0 : 0.0);
  }
  return c;
}

std::vector<std::vector<int>> clusters(const Eigen::VectorXd& f, double relative_gap) {
  std::vector<std::vector<int>> groups;
  for (Eigen::Index k = 0; k < f.size(); ++k) {
    if (k > 0 && f(k) - f(k - 1) <= relative_gap * std::abs(f(k))) groups.back().push_back(static_cast<int>(k));
    else groups.push_back({static_cast<int>(k)});
  }
  return groups;
}

}  // namespace gearvib::compare
