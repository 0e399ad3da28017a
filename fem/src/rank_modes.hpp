#pragma once
// Under mpirun, the modes of SLEPc's solve kept where SLEPc computed them (private header): each
// rank holds its own rows, and no process holds them whole unless an output asks for them
// (gather_kept_modes()). They outlive the PETSc objects of the solve, for the bounds, the sign of
// each mode and the fit. Rank 0 drives each operation with one command (mpi_runtime.hpp); every
// function here is collective unless it says otherwise.
#include <vector>

#include <Eigen/Dense>

#include "mpi_runtime.hpp"

namespace gearvib::fem {

/// This rank's rows [firsts[rank], firsts[rank + 1]) of the modes, local rows × modes.
struct RankModes {
  std::vector<int> firsts;  ///< the first row of each rank, then n
  Eigen::MatrixXd local;
  int first() const { return firsts[static_cast<std::size_t>(mpi_rank())]; }
};

/// The modes this rank keeps (empty `firsts` when none). Not collective.
RankModes& kept_modes();
/// On rank 0: whether the last solve kept its modes on the ranks. Not collective.
bool modes_on_ranks();

/// The values of `rows` (ascending solved rows, any rank's) of the kept modes, each from the rank
/// that holds it: rows.size() × modes. Every rank calls it with its own rows (for the fit's
/// cells, the bounds' columns outside its rows).
Eigen::MatrixXd kept_values(const std::vector<int>& rows);

/// On rank 0: column j of the kept modes becomes sign[j] × column order[j], for j < order.size()
/// (the others are dropped).
void reorder_kept_modes(const std::vector<int>& order, const std::vector<double>& sign);

/// Per mode, the largest |value| over the FE coordinates, free and tied (through their constraint
/// lines), on every rank's part (rank_dofs.hpp), the first coordinate in its numbering on a tie,
/// and that coordinate; and the rows from `limit` on (the reference and extra rows), whole.
struct ModeExtremes {
  std::vector<double> value;
  std::vector<double> coordinate;  ///< −1: no FE coordinate moves
  Eigen::MatrixXd tail;  ///< (n − limit) × modes
};
/// On rank 0.
ModeExtremes kept_extremes(int limit);

/// On rank 0: the modes `phi` (whole: solved coordinates × modes) kept on the ranks from here on,
/// each rank its rows [firsts[rank], firsts[rank + 1]).
void keep_on_ranks(const Eigen::MatrixXd& phi, const std::vector<int>& firsts);

/// On rank 0: the kept modes whole (n × modes; the ranks keep theirs).
Eigen::MatrixXd gather_kept_modes();
/// On rank 0: every rank frees its kept modes.
void drop_kept_modes();

/// On a worker rank: its part of rank 0's reorder, extremes, gather, drop or scatter.
void run_rank_modes_command(const Command& command);

}  // namespace gearvib::fem
