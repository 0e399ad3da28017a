#pragma once
// The numbers of the solved coordinates that the stages after the assembly read (private
// header): the same for the whole mesh on one process (dof_map.hpp) and for the ranks' parts
// under mpirun (rank_dofs.hpp). The solved coordinates are the free FE ones, then the reference
// and extra coordinates (never constrained).
#include <deal.II/base/types.h>

namespace gearvib::fem {

struct SolvedCoordinates {
  using Index = dealii::types::global_dof_index;
  Index n_fe = 0;       ///< FE coordinates
  int n_extra = 0;      ///< reference and extra coordinates
  int n = 0;            ///< solved coordinates
  int constrained = 0;  ///< FE coordinates tied or clamped

  /// Solved index of extra coordinate a.
  int extra_row(int a) const { return n - n_extra + a; }
  int n_constrained() const { return constrained; }
};

}  // namespace gearvib::fem
