// Error bounds, residuals and M-orthogonality of the computed modes (accuracy.hpp).
#include "accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "gearvib/core/format.hpp"
#include "pencil.hpp"
#include "rank_modes.hpp"
#include "shifted_factor.hpp"

namespace gearvib::fem {

/// A bound on each computed eigenvalue's distance to an eigenvalue of the exact pencil (K, M)
/// of the solved coordinates, from its residual in the norm of A⁻¹ = (K − σM)⁻¹ (one block solve
/// on the factor the solve already has). T = A⁻¹M is self-adjoint in the A inner product with
/// eigenvalues μ = 1/(λ − σ); for x with Rayleigh quotient ρ, ν = ρ − σ and r = Kx − ρMx,
/// ‖Tx − x/ν‖_A / ‖x‖_A = ε = ‖r‖_{A⁻¹} / (ν ‖x‖_A), so some μ_i lies within ε of 1/ν (linear
/// bound) and, when the other eigenvalues are at least δ away, within ε²/δ (Kato–Temple; δ from
/// the computed neighbours less their own linear bounds: it assumes no eigenvalue between them was
/// missed, which the dense reference of the stability suite checks). Mapped back to λ through
/// ν = 1/μ; the value reported is ρ, rounded to double. ρ and r are computed in long double: in double, the low modes of a
/// stiff solid cancel in Kx and the rounding of ρ, not the solve, would set the floor. What is
/// left of that rounding is added, u_ld √(row non-zeros) (|x|ᵀ|K||x| + |ρ| |x|ᵀ|M||x|) / xᵀMx
/// (the probabilistic bound of Higham & Mary 2019).
Accuracy bound_errors(const Pencil& pencil, const ShiftedFactor& factor, double sigma, Eigen::VectorXd& lambda, Eigen::MatrixXd& phi) {
  const int n_modes = static_cast<int>(lambda.size());
  const int n = pencil.n();
  const ResidualSums sums = pencil.residual_sums(phi, factor);
  Accuracy out;
  Eigen::VectorXd& bound = out.bound;
  const Eigen::VectorXd& rho = sums.rho;
  const double u = static_cast<double>(std::numeric_limits<long double>::epsilon()) / 2.0;
  Eigen::VectorXd mu(n_modes), eps(n_modes);
  for (int j = 0; j < n_modes; ++j) {
    const double nu = rho(j) - sigma;  // > 0: A is positive definite
    mu(j) = 1.0 / nu;
    eps(j) = std::sqrt(std::max(sums.r_z(j), 0.0)) / (nu * std::sqrt(std::max(nu * sums.x_m_x(j), 1e-300)));
  }
  bound.resize(n_modes);
  const auto to_lambda = [&](int j, double d_mu) {  // |Δν| for |Δμ| ≤ d_mu
    return d_mu < mu(j) ? d_mu / (mu(j) * (mu(j) - d_mu)) : std::numeric_limits<double>::infinity();
  };
  for (int j = 0; j < n_modes; ++j) {
    double gap = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n_modes; ++k)
      if (k != j) gap = std::min(gap, std::abs(mu(k) - mu(j)) - eps(k));
    // the top computed mode has uncomputed eigenvalues just above it: no gap known there
    if (j == n_modes - 1 && n_modes < n) gap = 0.0;
    double d_mu = eps(j);
    if (gap > eps(j)) d_mu = std::min(d_mu, eps(j) * eps(j) / gap);
    // the rounding of the long-double sums, and of ρ to the double it is reported in
    const double rounding = u * std::sqrt(sums.row_nnz) * (sums.abs_k(j) + std::abs(rho(j)) * sums.abs_m(j)) / sums.x_m_x(j);
    bound(j) = to_lambda(j, d_mu) + rounding + std::numeric_limits<double>::epsilon() * std::abs(rho(j));
  }
  // Report the Rayleigh quotients: their error is quadratic in the vector's, where the Ritz
  // values' follows the Lanczos tolerance (1e-12…1e-11 relative on the examples).
  Eigen::PermutationMatrix<Eigen::Dynamic> by_rho(n_modes);  // column j of the sorted set is column order(j)
  Eigen::VectorXi& order = by_rho.indices();
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rho(a) < rho(b); });
  // Permuted in place; the residual norms and Φᵀ M Φ go on to check_accuracy() in the same
  // order, so that it needs no second pass over K and M.
  const Eigen::VectorXd before = lambda;
  phi = phi * by_rho;
  if (phi.rows() == 0 && modes_on_ranks())  // the modes on the ranks, sorted there
    reorder_kept_modes(std::vector<int>(order.data(), order.data() + n_modes), std::vector<double>(static_cast<std::size_t>(n_modes), 1.0));
  out.mode_norm = by_rho.transpose() * sums.x_x.cwiseSqrt();
  bound = by_rho.transpose() * bound;
  out.phi_m_phi = by_rho.transpose() * sums.phi_m_phi * by_rho;
  out.residual_norm.resize(n_modes);
  for (int j = 0; j < n_modes; ++j) {
    const int from = order(j);
    const bool rigid = before(from) == 0.0;  // a deflated rigid-body mode stays exactly 0
    lambda(j) = rigid ? 0.0 : rho(from);
    out.residual_norm(j) = std::sqrt(rigid ? sums.k_k(from) : sums.r_r(from));  // K φ − λ M φ with that λ
  }
  return out;
}

/// Residuals and M-orthogonality against the options' tolerances.
void check_accuracy(const Accuracy& accuracy, const Pencil& pencil, const Eigen::VectorXd& lambda, const Eigen::MatrixXd& phi,
                    const SolveOptions& options, Solution& s, std::vector<SolverWarning>& warnings) {
  const double k_norm = pencil.k_norm, m_norm = pencil.m_norm;
  const int count = static_cast<int>(lambda.size());
  // |K φ − λ M φ| and Φᵀ M Φ from bound_errors() (its products in long double)
  s.residuals.resize(count);
  for (int j = 0; j < count; ++j) {
    const double norm = phi.rows() > 0 ? phi.col(j).norm() : accuracy.mode_norm(j);  // no rows: the modes on the ranks
    const double eta = accuracy.residual_norm(j) / ((k_norm + std::abs(lambda(j)) * m_norm) * norm);
    s.residuals(j) = eta;
    s.max_residual = std::max(s.max_residual, eta);
  }
  // Claimed digits of each flexible frequency: f ∝ √λ halves the relative error of λ.
  s.eigenvalue_bounds = accuracy.bound;
  s.digits = Eigen::VectorXd::Zero(count);
  s.min_digits = 16.0;
  for (int j = s.n_rigid; j < count; ++j) {
    const double lambda_j = std::max(lambda(j), std::numeric_limits<double>::min());
    // plus the rounding of f = √λ / 2π itself (2 u)
    s.digits(j) = std::clamp(-std::log10(0.5 * accuracy.bound(j) / lambda_j + 2.0 * std::numeric_limits<double>::epsilon()), 0.0, 15.9);
    s.min_digits = std::min(s.min_digits, s.digits(j));
  }
  using Kind = SolverWarning::Kind;
  if (const auto w = digits_warning(s, count, options.min_digits)) warnings.push_back(*w);
  s.orthogonality = (accuracy.phi_m_phi.topLeftCorner(count, count) - Eigen::MatrixXd::Identity(count, count)).cwiseAbs().maxCoeff();
  if (s.max_residual > options.residual_tolerance) warnings.push_back({Kind::residual, -1, -1, s.max_residual, options.residual_tolerance});
  if (s.orthogonality > options.orthogonality_tolerance)
    warnings.push_back({Kind::orthogonality, -1, -1, s.orthogonality, options.orthogonality_tolerance});
  if (s.rigid_deflated && s.rigid_residual > options.rigid_residual_tolerance)
    warnings.push_back({Kind::rigid_residual, -1, -1, s.rigid_residual, options.rigid_residual_tolerance});
}

}  // namespace gearvib::fem
