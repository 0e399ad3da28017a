#pragma once
// The FE solve's coordinates (private header): the triangulation and DoFs of the elastic solids,
// the reference-node ties and clamps as constraint lines, and the numbering of the solved
// coordinates (free FE coordinates, then the reference and extra ones). The coupling geometry is
// checked here, before any assembly.
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <deal.II/base/point.h>
#include <deal.II/lac/affine_constraints.h>

#include "discretisation.hpp"
#include "row_assembly.hpp"
#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

class DofMap {
 public:
  using Index = dealii::types::global_dof_index;
  /// The grid of `problem`'s mesh and its DoFs (METIS subdomains under mpirun), the curved map
  /// when `curved`, the ties and clamps, the solved numbering. Throws io::InputError for a
  /// coupling surface the mesh does not have (coupled_dofs()).
  DofMap(const Problem& problem, bool curved);

  std::shared_ptr<Discretisation> fields;  ///< triangulation, DoFs, mapping; later the mode fields
  Index n_fe = 0, n_total = 0;         ///< FE coordinates; and with the extra ones
  int n_extra = 0;
  int n = 0;                           ///< solved coordinates
  std::vector<dealii::Point<3>> support;  ///< support point of each FE coordinate
  std::vector<unsigned> local_component;  ///< displacement component of each cell-local coordinate
  std::vector<unsigned> component;        ///< and of each global FE coordinate
  dealii::AffineConstraints<double> constraints;
  std::vector<int> reduced;               ///< solved index of each coordinate, −1 when constrained
  /// Under mpirun: the first FE coordinate of each METIS subdomain, then n_fe (empty: even split).
  std::vector<Index> subdomain_first;

  /// Solved index of extra coordinate a (−1 when constrained).
  int extra_row(int a) const { return reduced[n_fe + static_cast<Index>(a)]; }
  int n_constrained() const { return static_cast<int>(constraints.n_constraints()); }
  /// Under mpirun: the first solved row of each rank, then n (assembled_rows.hpp).
  std::vector<int> row_split() const;
  /// How the local coordinates of each cell enter the solved ones (row_assembly.hpp).
  CellMaps cell_maps() const;
  /// The same for one cell, appended to `into` (`local`: room for its DoF indices).
  void append_cell_map(const dealii::DoFHandler<3>::active_cell_iterator& cell, std::vector<Index>& local, CellMaps& into) const;
  /// The rigid-body modes of each connected piece of free elastic bodies on the solved
  /// coordinates (solved coordinates × 6 pieces), not yet M-orthonormal.
  Eigen::MatrixXd free_body_motions() const;

 private:
  void partition();
  void make_curved_mapping();
  std::vector<Index> coupled_dofs(const ReferenceNode& ref) const;
  void tie_reference_nodes();

  const Problem& problem_;
};

}  // namespace gearvib::fem
