#pragma once
// K and M of the solved coordinates as blocks of compressed rows, the form in which each process
// assembles its own rows (row_assembly.hpp) and PETSc takes them (private header, no deal.II).
#include <algorithm>
#include <vector>

namespace gearvib::fem {

/// Rows [firsts[r], firsts[r + 1]) of an n-row matrix are rank r's: contiguous and rank-ascending,
/// as PETSc needs; firsts has ranks + 1 entries, from 0 to n. Under mpirun the split is each
/// rank's free FE coordinates, then the reference and extra ones on the last rank
/// (rank_dofs.hpp).

/// The rank whose rows hold `row`, under the split `firsts`.
inline int rank_of_row(const std::vector<int>& firsts, int row) {
  return static_cast<int>(std::upper_bound(firsts.begin(), firsts.end(), row) - firsts.begin()) - 1;
}

/// How many rows each rank holds under the split `firsts`: MPI_Gatherv's and MPI_Scatterv's counts
/// for a column of the rows, whose displacements are firsts itself.
inline std::vector<int> rows_of_each_rank(const std::vector<int>& firsts) {
  std::vector<int> counts(firsts.size() - 1);
  for (std::size_t r = 0; r < counts.size(); ++r) counts[r] = firsts[r + 1] - firsts[r];
  return counts;
}

/// Rows [first, first + pointers.size() − 1) of a matrix of the solved coordinates: each row's
/// columns ascending, its entries in [pointers[k], pointers[k + 1]) (numbered from 0 in this block).
struct CompressedRows {
  int first = 0;
  std::vector<int> pointers{0};
  std::vector<int> columns;
  std::vector<double> values;
  int rows() const { return static_cast<int>(pointers.size()) - 1; }
};

/// What one process's assembly gives: its rows of K and M, exactly symmetric over all processes
/// (entry (i, j) and (j, i) add the same numbers in the same order, wherever the two rows are),
/// exact zeros left out; and the totals over the cells it counts (each cell counts on one process).
struct AssembledRows {
  CompressedRows k, m;
  std::vector<double> body_mass;  ///< ∫ρ dV of each group
  long long folded = 0;           ///< cells with det J ≤ 0 at a quadrature point
  long long first_folded = -1;    ///< the lowest such cell (its index in the whole mesh), −1: none
  double k_norm = 0.0, m_norm = 0.0;  ///< the largest row sum of |entries| (the 1-norm)
  long long k_entries = 0;        ///< entries of K
};

/// On a rank r > 0 of an MPI run: assembles its rows [first, first + count) of n from the cells of
/// its part (rank_dofs.hpp) and adds the totals up on rank 0 (reduce_totals()). Defined in
/// row_assembly.cpp.
AssembledRows receive_and_assemble(int n, int first, int count);

/// The totals of every rank's AssembledRows, on rank 0: masses and folded cells added, the lowest
/// folded cell, the largest norms, the entries added. Collective.
void reduce_totals(AssembledRows& mine);

}  // namespace gearvib::fem
