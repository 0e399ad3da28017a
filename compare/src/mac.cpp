#include "gearvib/compare/mac.hpp"

#include <cassert>

namespace gearvib::compare {

namespace {

Eigen::MatrixXd mac_from(const Eigen::MatrixXd& cross, const Eigen::VectorXd& a_norms,
                         const Eigen::VectorXd& b_norms) {
  Eigen::MatrixXd m(cross.rows(), cross.cols());
  for (Eigen::Index i = 0; i < cross.rows(); ++i)
    for (Eigen::Index j = 0; j < cross.cols(); ++j) {
      const double d = a_norms(i) * b_norms(j);
      m(i, j) = d > 0.0 ? cross(i, j) * cross(i, j) / d : 0.0;
    }
  return m;
}

}  // namespace

Eigen::MatrixXd mac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  assert(A.rows() == B.rows());
  return mac_from(A.transpose() * B, A.colwise().squaredNorm().transpose(),
                  B.colwise().squaredNorm().transpose());
}

Eigen::MatrixXd mac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W) {
  assert(A.rows() == B.rows() && W.rows() == A.rows() && W.cols() == A.rows());
  const Eigen::MatrixXd WB = W * B;
  return mac_from(A.transpose() * WB, (A.transpose() * W * A).diagonal(),
                  (B.transpose() * WB).diagonal());
}

}  // namespace gearvib::compare
