#pragma once
// The assembly of K and M on the solved coordinates, straight into compressed rows (private
// header). One process assembles all rows from its triangulation; under mpirun every rank
// assembles its own block of rows from the cells of its part of the mesh that touch it, as a
// batch of separate cells (their corners, curved positions, material and coordinate maps) that it
// builds itself (rank_dofs.hpp).
#include <vector>

#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping.h>

#include "assembled_rows.hpp"

namespace gearvib::fem {

struct Discretisation;  // discretisation.hpp
struct Problem;         // gearvib/fem/problem.hpp


/// How each cell-local coordinate of a list of cells enters the solved coordinates: local
/// coordinate i of cell c has the entries [start[c dofs + i], start[c dofs + i + 1]) of `index`
/// (solved coordinates) and `weight`. A free coordinate is its own solved one with weight 1, a
/// tied one its reference node's with the RBE2 weights, a clamped one has none.
struct CellMaps {
  unsigned dofs = 0;  ///< per cell
  std::vector<int> start{0};
  std::vector<int> index;
  std::vector<double> weight;
  std::size_t cells() const { return dofs ? (start.size() - 1) / dofs : 0; }
};

/// An isotropic solid: Young's modulus (Pa), Poisson's ratio, density (kg/m³).
struct Solid {
  double youngs_modulus = 0.0, poisson_ratio = 0.0, density = 0.0;
};

/// Entries added after the cells (the springs and inertias of the extra coordinates): solved
/// indices, a symmetric set (each (i, j) with its (j, i) and the same value).
struct Entries {
  std::vector<int> row, column;
  std::vector<double> value;
};

/// The problem's materials, one per mesh group, as the assembly takes them.
std::vector<Solid> solids_of(const Problem& problem);
/// The springs and inertias of the problem's extra coordinates as entries, extra coordinate a
/// being solved row first_row + a.
void extra_entries(const Problem& problem, int first_row, Entries& k, Entries& m);

/// Rows [first, first + count) of K (step-8 elasticity) and M (consistent mass) of the n solved
/// coordinates from `cells` (the material id of each indexes `solids`), whose coordinates `maps`
/// maps; cell matrices on all threads (WorkStream), added in the order of `cells`. The masses and
/// folded cells of the totals count the cells with counted[c] (their index: cell_index[c]).
///
/// The coordinates from `reference_first` on (reference and extra, numbered last) are the last
/// rank's rows, whose entries come in three parts, so that no rank integrates a tied cell only
/// for them: in this rank's FE columns, from every cell (as those columns' own rows have them);
/// among the reference coordinates, from the counted cells only; in other ranks' FE columns,
/// none (merge_reference_rows() brings them). A rank without those rows puts into `reference`
/// what the last rank takes from it: its counted cells' entries among the reference coordinates,
/// and its rows' entries in the reference columns, transposed. On one process every cell is
/// counted and every column is this rank's: all entries, as one sum.
struct ReferenceEntries {
  Entries k, m;
};
AssembledRows assemble_rows(const std::vector<dealii::DoFHandler<3>::active_cell_iterator>& cells, const std::vector<char>& counted,
                            const std::vector<int>& cell_index, const CellMaps& maps, const dealii::Mapping<3>& mapping,
                            const dealii::FESystem<3>& fe, const dealii::Quadrature<3>& quadrature, const std::vector<Solid>& solids,
                            int n, int first, int count, int reference_first, const Entries& extra_k, const Entries& extra_m,
                            ReferenceEntries* reference = nullptr);

/// The cells one rank assembles, as separate cells: everything assemble_rows() needs of them.
struct CellBatch {
  int order = 1;
  bool curved = false;
  std::vector<Solid> solids;
  std::vector<int> group, cell_index;
  std::vector<char> counted;
  std::vector<double> corners;    ///< 4 × 3 per cell
  std::vector<int> vertices;      ///< 4 per cell: the corners' vertex numbers in the mesh
  std::vector<double> positions;  ///< curved: the position of each cell-local coordinate's support point
  int reference_first = 0;        ///< the first reference or extra coordinate (assemble_rows())
  CellMaps maps;
  Entries extra_k, extra_m;
};

/// A batch to rank `to`, point to point (a rank's cells of the mode fields to rank 0). Throws
/// std::runtime_error for a batch beyond MPI's counts, after telling rank `to`.
void send_cells(const CellBatch& batch, int to);
/// Assembles rows [first, first + count) of n from a batch: its cells as a triangulation of
/// separate cells with their own DoFs (the cell-local numbering is the mesh's: the same corners in
/// the same order), then assemble_rows() and merge_reference_rows(). Every rank of an MPI run
/// assembles this way, rank 0 included, so that both triangles of K and M come out of the same
/// arithmetic. Collective.
AssembledRows assemble_batch(const CellBatch& batch, int n, int first, int count);
/// The batch rank `from` sends this rank (send_cells()); throws std::runtime_error when it sent
/// none.
CellBatch receive_cells(int from);
/// A batch's cells as a triangulation of separate cells in `fields` (made for the batch's order),
/// in the batch's order; none for an empty batch (rows of extra coordinates alone: deal.II has no
/// empty triangulation). With `shared_corners`, cells that share a vertex of the mesh share it here
/// (and the DoFs on it): the batch's piece of the mesh, connected as in the mesh.
std::vector<dealii::DoFHandler<3>::active_cell_iterator> separate_cells(const CellBatch& batch, Discretisation& fields,
                                                                        bool shared_corners = false);
/// The last rank's reference rows completed from the other ranks' ReferenceEntries, added in rank
/// order; each other rank sends its own. Entry (R, j) of another rank's column j is that rank's
/// (j, R), and the block among the reference coordinates adds each rank's part in rank order,
/// each part symmetric: K and M stay symmetric bit for bit. Collective.
void merge_reference_rows(AssembledRows& mine, const ReferenceEntries& reference, int reference_first);

}  // namespace gearvib::fem
