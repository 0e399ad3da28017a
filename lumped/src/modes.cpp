#include "gearvib/lumped/modes.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "gearvib/lumped/scene.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"

namespace gearvib::lumped {

using io::format_number;

int structural_rigid_modes(const System& system) {
  const int n = system.n_dofs();
  if (system.constraint_rows.rows() == 0) return system.constraint_rows.cols() == n ? n : -1;
  double length = 0.0;
  for (double r : system.body_radius) length += r;
  length = system.body_radius.empty() ? 1.0 : length / system.body_radius.size();
  Eigen::MatrixXd B = Eigen::MatrixXd(system.constraint_rows);
  for (int j = 0; j < n; ++j) {
    const Family f = system.coordinates[j].family;
    if (f == Family::torsional || f == Family::tilt) B.col(j) /= length;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(B);
  qr.setThreshold(1e-10);
  return n - static_cast<int>(qr.rank());
}

namespace {

/// One dense solve of the scaled problem in arithmetic `Scalar`.
struct Attempt {
  Eigen::VectorXd eigenvalues;
  Eigen::MatrixXd vectors;  // of the scaled problem, orthonormal
  Eigen::VectorXd digits;
  int n_rigid = 0;
  double min_digits = 16.0;
  double condition = 1.0;
  int unresolved = -1;  // a flexible mode the solve cannot tell from zero, or −1
  bool converged = false;
};

/// Solves M^{-1/2} K M^{-1/2} v = ω² v with the scaled matrix formed in `Scalar` too, so that
/// a long double solve is not limited by a double rounding of its input.
template <typename Scalar>
Attempt attempt(const Eigen::MatrixXd& K, const Eigen::VectorXd& m, int expected_rigid) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  Attempt a;
  const Vector scale = m.cast<Scalar>().cwiseSqrt().cwiseInverse();
  const Matrix A = scale.asDiagonal() * K.cast<Scalar>() * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix> solver(A, Eigen::ComputeEigenvectors);
  a.converged = solver.info() == Eigen::Success;
  if (!a.converged) return a;
  a.eigenvalues = solver.eigenvalues().template cast<double>();
  a.vectors = solver.eigenvectors().template cast<double>();
  const int n = static_cast<int>(K.rows());
  const double top = std::max(a.eigenvalues.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  // A backward-stable dense solver perturbs every eigenvalue by up to about n ε ‖A‖; ten
  // times that is indistinguishable from zero.
  const double error = n * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) * top;
  const double resolution = 10.0 * error;
  if (expected_rigid >= 0) {
    a.n_rigid = expected_rigid;
    if (expected_rigid < n && a.eigenvalues(expected_rigid) <= resolution) a.unresolved = expected_rigid;
  } else {
    while (a.n_rigid < n && a.eigenvalues(a.n_rigid) <= resolution) ++a.n_rigid;
  }
  a.digits = Eigen::VectorXd::Zero(n);
  for (int r = a.n_rigid; r < n; ++r) {
    const double lambda = std::max(a.eigenvalues(r), std::numeric_limits<double>::min());
    a.digits(r) = std::clamp(-std::log10(0.5 * error / lambda), 0.0, 15.9);
    a.min_digits = std::min(a.min_digits, a.digits(r));
  }
  if (a.n_rigid < n) a.condition = top / std::max(a.eigenvalues(a.n_rigid), std::numeric_limits<double>::min());
  return a;
}

}  // namespace

void ModalOptions::validate() const {
  io::require(fallback_digits >= 0.0 && fallback_digits <= 20.0, "ModalOptions", "fallback_digits",
              format_number(fallback_digits), "must lie in [0, 20]");
  io::require(min_digits >= 0.0 && min_digits <= 20.0, "ModalOptions", "min_digits", format_number(min_digits),
              "must lie in [0, 20]");
  io::require(accuracy_tolerance > 0.0, "ModalOptions", "accuracy_tolerance", format_number(accuracy_tolerance),
              "must be > 0");
}

ModalResult solve_modes(const System& system, const ModalOptions& options) {
  options.validate();
  ModalResult result;
  const int n = system.n_dofs();
  const Eigen::MatrixXd& K = system.stiffness;
  const Eigen::VectorXd& m = system.mass;
  if (n == 0 || !(m.array() > 0.0).all() || !K.allFinite() || !m.allFinite()) {
    result.status = Status::failed;
    result.message = "the model has no coordinates, a non-positive or non-finite mass, or a "
                     "non-finite stiffness";
    return result;
  }
  const Eigen::VectorXd scale = m.cwiseSqrt().cwiseInverse();
  const int expected = options.check_null_space ? structural_rigid_modes(system) : -1;

  Attempt a = attempt<double>(K, m, expected);
  if (a.converged && options.extended_precision &&
      (a.unresolved >= 0 || a.min_digits < options.fallback_digits)) {
    Attempt b = attempt<long double>(K, m, expected);
    if (b.converged) {
      a = std::move(b);
      result.precision = "long double";
    }
  }
  if (!a.converged) {
    result.status = Status::failed;
    result.message = "the symmetric eigensolver did not converge";
    return result;
  }
  result.eigenvalues = a.eigenvalues;
  result.shapes = scale.asDiagonal() * a.vectors;
  result.n_rigid = a.n_rigid;
  result.digits = a.digits;
  result.min_digits = a.min_digits;
  result.condition = a.condition;
  result.frequencies_hz = Eigen::VectorXd::Zero(n);
  for (int r = result.n_rigid; r < n; ++r)
    result.frequencies_hz(r) = std::sqrt(std::max(result.eigenvalues(r), 0.0)) / (2.0 * M_PI);

  if (options.diagnostics) {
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
  }

  // A clearly negative ω² cannot come from a positive semi-definite K.
  const double top = result.eigenvalues.cwiseAbs().maxCoeff();
  const double floor = -10.0 * n * std::numeric_limits<double>::epsilon() * top;
  if (result.eigenvalues(0) < floor) {
    result.status = Status::failed;
    result.message = "K is not positive semi-definite: omega^2 = " +
                     format_number(result.eigenvalues(0)) + " rad^2/s^2";
    return result;
  }
  auto inaccurate = [&](const std::string& why) {
    if (result.status != Status::success) return;
    result.status = Status::inaccurate;
    result.message = why;
  };
  if (a.unresolved >= 0)
    inaccurate("mode " + std::to_string(a.unresolved + 1) + " is flexible by the structure of K, but its omega^2 = " +
               format_number(result.eigenvalues(a.unresolved)) +
               " rad^2/s^2 cannot be told from zero beside omega^2_max = " + format_number(top) +
               " (" + result.precision + "): its frequency is not reliable");
  if (result.min_digits < options.min_digits) {
    int worst = result.n_rigid;
    for (int r = result.n_rigid; r < n; ++r)
      if (result.digits(r) < result.digits(worst)) worst = r;
    inaccurate("mode " + std::to_string(worst + 1) + " at " + format_number(result.frequencies_hz(worst)) +
               " Hz keeps about " + format_number(std::floor(result.digits(worst) * 10) / 10) +
               " significant digits (omega^2_max/omega^2 = " + format_number(result.condition) +
               ", " + result.precision + ")");
  }
  if (!(result.max_residual <= options.accuracy_tolerance) ||
      !(result.orthogonality_error <= options.accuracy_tolerance))
    inaccurate("max relative residual " + format_number(result.max_residual) +
               " or M-orthogonality error " + format_number(result.orthogonality_error) +
               " exceeds " + format_number(options.accuracy_tolerance));
  return result;
}

}  // namespace gearvib::lumped
