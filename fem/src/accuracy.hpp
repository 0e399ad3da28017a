#pragma once
// The accuracy of the computed modes (private header): a bound on each eigenvalue's error from
// its residual (in the norm of (K − σM)⁻¹, with the factor the solve has), the residuals and the
// M-orthogonality, checked against the options' tolerances.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

class Pencil;
class ShiftedFactor;

/// What bound_errors() measures of each mode, for check_accuracy().
struct Accuracy {
  Eigen::VectorXd bound;          ///< on |λ − λ_exact|, rad²/s²
  Eigen::VectorXd residual_norm;  ///< |K φ − λ M φ|
  Eigen::MatrixXd phi_m_phi;      ///< Φᵀ M Φ
  Eigen::VectorXd mode_norm;      ///< |φ|
};

/// Bounds the error of each pair (`lambda`, `phi`) and replaces each λ by its Rayleigh quotient,
/// the pairs sorted by it; `n` is the pencil's size (the top pair of fewer than n has no known
/// gap above it). A `phi` of no rows stands for the modes kept on the ranks (rank_modes.hpp),
/// which are sorted there.
Accuracy bound_errors(const Pencil& pencil, const ShiftedFactor& factor, double sigma, Eigen::VectorXd& lambda, Eigen::MatrixXd& phi);

/// The first lambda.size() modes' residuals, digits and M-orthogonality into `s`, and a warning
/// for each tolerance of `options` they miss.
void check_accuracy(const Accuracy& accuracy, const Pencil& pencil, const Eigen::VectorXd& lambda, const Eigen::MatrixXd& phi,
                    const SolveOptions& options, Solution& s, std::vector<SolverWarning>& warnings);

}  // namespace gearvib::fem
