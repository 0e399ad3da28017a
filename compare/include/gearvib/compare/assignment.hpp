#pragma once
/// \file
/// Optimal assignment (Hungarian method) for pairing modes.

#include <vector>

#include <Eigen/Core>

namespace gearvib::compare {

/// The assignment of rows to columns of `cost` (rows ≤ cols) with the least total cost, by the
/// Hungarian method in O(rows² · cols): result[i] is the column of row i. Throws
/// std::invalid_argument when rows > cols or an entry is not finite.
std::vector<int> min_cost_assignment(const Eigen::MatrixXd& cost);

}  // namespace gearvib::compare
