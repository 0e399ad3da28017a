#pragma once
// The solved coordinates under mpirun (private header): each rank's part of the mesh, its METIS
// subdomain and the ghost layer of cells that share a vertex with it, as a
// parallel::fullydistributed::Triangulation with its own DoFs; and the ties, clamps and solved
// numbering of the coordinates it sees, decided on the ranks. Rank 0 reads the mesh once, splits
// it and sends each rank its cells; no rank then holds the whole triangulation, DoFs or
// constraints. Each rank builds from its part the batches of cells it assembles and fits. The
// numbering: each rank's free FE coordinates in deal.II's order of its own DoFs, rank after rank,
// then the reference and extra coordinates on the last rank. docs/scale.md, "What runs in
// parallel today".
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/tria_description.h>

#include "row_assembly.hpp"
#include "solved_coordinates.hpp"
#include "ties.hpp"
#include "gearvib/fem/problem.hpp"

namespace gearvib::fem {

/// What a rank is sent of the problem beside its cells (rank_dofs.cpp lists its fields once).
struct RankProblem {
  int order = 2;
  bool curved = false;
  bool clamps = false;     ///< some FE nodes are clamped (their flags come with the cells)
  bool deflate = false;    ///< free bodies: the rigid-body motions are wanted
  std::vector<ReferenceNode> nodes;  ///< tied_nodes(), in order (names and keys left empty)
  int n_extra = 0;
  std::vector<Solid> solids;
  Entries extra_k, extra_m;  ///< the extra coordinates' springs and inertias, by extra index (the last rank's)
  std::vector<int> cell;       ///< the mesh cells of this rank's part, ascending
  std::vector<int> vertices;   ///< 4 per cell: its corners' vertex numbers in the mesh
  std::vector<double> mid_edge;  ///< curved: 6 × 3 per cell, the mid-edge nodes in kCellEdges order
  std::vector<char> clamped;   ///< clamps: per cell, whether the node of each support point is clamped
  std::vector<int> piece;      ///< deflate: the connected piece of each cell (piece_of_cell())
};

class RankDofs : public SolvedCoordinates {
 public:
  /// On rank 0, with every other rank in receive(): splits `problem`'s mesh (METIS), sends each
  /// rank its part and builds its own. Collective. Throws io::InputError for a tie the mesh cannot
  /// make (the same errors as on one process: ties.hpp), on rank 0 after every rank knows it.
  static void distribute(const Problem& problem, bool curved);
  /// On a worker rank: its part of distribute().
  static void receive();

  /// The first solved row of each rank, then n (assembled_rows.hpp).
  std::vector<int> firsts;
  /// On rank 0: the rows, the cells each rank assembles, and the cells assembled on two or more
  /// ranks (each counted once).
  std::vector<int> rows_per_rank;
  std::vector<long long> cells_per_rank;
  long long cells_on_several_ranks = 0;
  /// On rank 0, for free bodies (RankProblem::deflate): the rigid-body motions of each connected
  /// piece about the mean of its support points, solved coordinates × 6 pieces.
  Eigen::MatrixXd rigid_motions;

  /// The cells this rank assembles (assembled = true: every cell that touches its rows, counted
  /// on the first rank it touches; a cell without free coordinates on its owner) or, for the fit,
  /// those it counts, as a batch (row_assembly.hpp).
  /// With `coordinates`, also the FE coordinate of each cell-local one of the batch's cells.
  CellBatch batch(bool assembled, std::vector<dealii::types::global_dof_index>* coordinates = nullptr) const;
  /// Per mode, this rank's largest |value| over its own FE coordinates (a free one its row of
  /// `local`, whose first row is `first`; a tied one through its line over `tail`, the reference
  /// and extra rows) and that coordinate; the first one on a tie. 0 and −1 without coordinates.
  void largest_values(const Eigen::MatrixXd& local, int first, const Eigen::MatrixXd& tail, std::vector<double>& value,
                      std::vector<double>& coordinate) const;

  /// The coordinates of this rank's cells (its own and its ghosts'): how many, the place of
  /// coordinate i among them and the coordinate at a place; each one's owner rank.
  std::size_t n_seen() const;
  std::size_t seen_at(dealii::types::global_dof_index i) const;
  dealii::types::global_dof_index seen_coordinate(std::size_t at) const;
  int owner(dealii::types::global_dof_index i) const;
  /// How coordinate i (of this rank's cells) enters the solved ones, appended to `maps` (a free one
  /// its row, a tied one its RBE2 line, a clamped one none).
  void append_map(dealii::types::global_dof_index i, CellMaps& maps) const;

  /// This rank's part from its problem and the description of its cells. Collective.
  RankDofs(RankProblem facts, dealii::TriangulationDescription::Description<3, 3> description);
  ~RankDofs();

 private:
  struct Seen;  // what this rank knows of each coordinate of its cells
  void tie(TieError& error);
  void number();
  void motions_of_free_bodies();
  std::pair<bool, bool> roles(std::size_t c, std::vector<int>& touched) const;

  RankProblem facts_;
  dealii::FESystem<3> fe_;
  std::unique_ptr<dealii::parallel::fullydistributed::Triangulation<3>> triangulation_;
  dealii::DoFHandler<3> dof_handler_;
  std::vector<dealii::DoFHandler<3>::active_cell_iterator> cells_;  ///< this rank's cells, in facts_.cell's order
  std::vector<unsigned char> edge_of_line_;  ///< 6 per cell: the kCellEdges edge of each of deal.II's lines
  std::unique_ptr<Seen> seen_;
  int n_free_ = 0;  ///< the solved FE coordinates of all ranks
  TieError error_;  ///< the first tie the mesh cannot make (the same on every rank)
};

/// This rank's part (null before the first distribute() or receive()).
std::unique_ptr<RankDofs>& rank_dofs();

}  // namespace gearvib::fem
