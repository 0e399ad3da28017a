#include "gearvib/lumped/modes.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "gearvib/lumped/scene.hpp"

namespace gearvib::lumped {

const char* to_string(ModalStatus status) {
  switch (status) {
    case ModalStatus::success: return "success";
    case ModalStatus::inaccurate: return "inaccurate";
    case ModalStatus::failed: return "failed";
  }
  return "";
}

ModalResult solve_modes(const System& system, const ModalOptions& options) {
  ModalResult result;
  const int n = system.n_dofs();
  const Eigen::MatrixXd& K = system.stiffness;
  const Eigen::VectorXd& m = system.mass;
  if (n == 0 || !(m.array() > 0.0).all() || !K.allFinite() || !m.allFinite()) {
    result.status = ModalStatus::failed;
    result.message = "the model has no coordinates, a non-positive or non-finite mass, or a "
                     "non-finite stiffness";
    return result;
  }
  const Eigen::VectorXd scale = m.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd A = scale.asDiagonal() * K * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(A, Eigen::ComputeEigenvectors);
  if (solver.info() != Eigen::Success) {
    result.status = ModalStatus::failed;
    result.message = "the symmetric eigensolver did not converge";
    return result;
  }
  result.eigenvalues = solver.eigenvalues();
  result.shapes = scale.asDiagonal() * solver.eigenvectors();

  const double top = std::max(result.eigenvalues.cwiseAbs().maxCoeff(), 0.0);
  const double threshold = options.rigid_tolerance * top;
  result.frequencies_hz.resize(n);
  for (int r = 0; r < n; ++r) {
    const double lambda = result.eigenvalues(r);
    if (lambda <= threshold) {
      ++result.n_rigid;
      result.frequencies_hz(r) = 0.0;
    } else {
      result.frequencies_hz(r) = std::sqrt(lambda) / (2.0 * M_PI);
    }
  }
  // Eigenvalues ascend, so every rigid-body mode comes first; a clearly negative ω² cannot come
  // from a positive semi-definite K and means the model or the solve is broken.
  if (result.eigenvalues(0) < -threshold) {
    result.status = ModalStatus::failed;
    result.message = "K is not positive semi-definite: omega^2 = " +
                     format_number(result.eigenvalues(0)) + " rad^2/s^2";
  }

  const double k_norm = K.norm();
  const Eigen::MatrixXd residual =
      K * result.shapes - m.asDiagonal() * result.shapes * result.eigenvalues.asDiagonal();
  for (int r = 0; r < n; ++r) {
    const double denominator = k_norm * result.shapes.col(r).norm();
    if (denominator > 0.0)
      result.max_residual = std::max(result.max_residual, residual.col(r).norm() / denominator);
  }
  const Eigen::MatrixXd gram = result.shapes.transpose() * m.asDiagonal() * result.shapes;
  result.orthogonality_error = (gram - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff();

  if (result.status == ModalStatus::success &&
      (!(result.max_residual <= options.accuracy_tolerance) ||
       !(result.orthogonality_error <= options.accuracy_tolerance))) {
    result.status = ModalStatus::inaccurate;
    result.message = "max relative residual " + format_number(result.max_residual) +
                     " or M-orthogonality error " + format_number(result.orthogonality_error) +
                     " exceeds " + format_number(options.accuracy_tolerance);
  }
  return result;
}

}  // namespace gearvib::lumped
