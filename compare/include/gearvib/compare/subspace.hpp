#pragma once
/// \file
/// Comparing mode sets beyond single vectors: principal angles between subspaces (for
/// clusters of close modes), cross-orthogonality, COMAC, and clusters of near-repeated roots.

#include <vector>

#include <Eigen/Core>

namespace gearvib::compare {

/// Cosines of the principal angles between the column spaces of A (n × p) and B (n × q) in
/// the inner product xᵀWy (W symmetric positive definite, e.g. a mass matrix), descending,
/// min(p, q) of them in [0, 1]. 1 for a direction both spaces share, 0 for an orthogonal one:
/// a degenerate pair rotated within its plane compares as two cosines of 1. Throws
/// std::invalid_argument when a set is rank-deficient or the sizes disagree.
Eigen::VectorXd principal_cosines(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W);

/// Cross-orthogonality AᵀWB (p × q): the identity for the same mass-normalised set.
Eigen::MatrixXd cross_orthogonality(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W);

/// COMAC per coordinate i over paired columns (A.col(k) with B.col(k)):
/// (Σ_k |a_ik b_ik|)² / (Σ_k a_ik² Σ_k b_ik²), in [0, 1]; low where the models disagree.
/// Columns should be scaled alike (e.g. both mass-normalised, signs aligned by the caller or
/// not: the absolute values make it sign-free). A coordinate zero in both gives 1.
Eigen::VectorXd comac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

/// Groups of indices of ascending `frequencies` whose neighbours lie within `relative_gap`
/// of each other (f_{k+1} − f_k ≤ relative_gap · f_{k+1}): clusters of close modes, every index
/// in exactly one group.
std::vector<std::vector<int>> clusters(const Eigen::VectorXd& frequencies, double relative_gap);

}  // namespace gearvib::compare
