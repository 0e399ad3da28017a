#pragma once
/// \file
/// The modal assurance criterion between two sets of mode shapes.

#include <Eigen/Core>

namespace gearvib::compare {

/// MAC matrix, entry (i, j) = |a_iᵀ b_j|² / ((a_iᵀ a_i)(b_jᵀ b_j)) in [0, 1], for the columns
/// of A (n × p) and B (n × q); invariant to the scale and sign of every column. A zero column
/// gives a zero row or column.
Eigen::MatrixXd mac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

/// Weighted MAC: |a_iᵀ W b_j|² / ((a_iᵀ W a_i)(b_jᵀ W b_j)) with W (n × n) symmetric positive
/// semi-definite, e.g. the mass matrix, so that translations and rotations weigh alike.
Eigen::MatrixXd mac(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& W);

}  // namespace gearvib::compare
