#pragma once
// The FE solve's coordinates on one process (private header): the triangulation and DoFs of the
// elastic solids, the reference-node ties and clamps as constraint lines (ties.hpp), and the
// numbering of the solved coordinates (free FE coordinates, then the reference and extra ones).
// The coupling geometry is checked here, before any assembly. Under mpirun each rank holds its
// part instead (rank_dofs.hpp).
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <deal.II/base/point.h>
#include <deal.II/lac/affine_constraints.h>

#include "discretisation.hpp"
#include "row_assembly.hpp"
#include "solved_coordinates.hpp"
#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

class DofMap : public SolvedCoordinates {
 public:
  /// The grid of `problem`'s mesh and its DoFs, the curved map when `curved`, the ties and
  /// clamps, the solved numbering. Throws io::InputError for a
  /// coupling surface the mesh does not have (coupled_dofs()).
  DofMap(const Problem& problem, bool curved);

  std::shared_ptr<Discretisation> fields;  ///< triangulation, DoFs, mapping; later the mode fields
  Index n_total = 0;                   ///< FE and extra coordinates
  std::vector<dealii::Point<3>> support;  ///< support point of each FE coordinate
  std::vector<unsigned> local_component;  ///< displacement component of each cell-local coordinate
  std::vector<unsigned> component;        ///< and of each global FE coordinate
  dealii::AffineConstraints<double> constraints;
  std::vector<int> reduced;               ///< solved index of each coordinate, −1 when constrained

  /// How the local coordinates of each cell enter the solved ones (row_assembly.hpp).
  CellMaps cell_maps() const;
  /// The same for one cell, appended to `into` (`local`: room for its DoF indices).
  void append_cell_map(const dealii::DoFHandler<3>::active_cell_iterator& cell, std::vector<Index>& local, CellMaps& into) const;
  /// The rigid-body modes of each connected piece of free elastic bodies on the solved
  /// coordinates (solved coordinates × 6 pieces), not yet M-orthonormal.
  Eigen::MatrixXd free_body_motions() const;

 private:
  void make_curved_mapping();
  std::vector<Index> coupled_dofs(const ReferenceNode& ref, int node) const;
  void tie_reference_nodes();

  const Problem& problem_;
};

}  // namespace gearvib::fem
