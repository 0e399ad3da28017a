#pragma once
// The discretisation of a solved FE model (private header): its triangulation, finite element,
// DoFs and mapping, and the mode fields on them, kept for writing the mode shapes.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_fe_field.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

/// Members in the order deal.II's subscriptions need: each object outlives those that point to
/// it (the curved mapping points to the DoFs and the positions, the DoFs to the triangulation).
struct Discretisation {
  explicit Discretisation(int order)
      : fe(dealii::FE_SimplexP<3>(static_cast<unsigned>(order)), 3),
        straight(dealii::FE_SimplexP<3>(1)) {}
  dealii::Triangulation<3> triangulation;
  dealii::FESystem<3> fe;
  dealii::MappingFE<3> straight;  ///< affine cells
  dealii::DoFHandler<3> dof_handler;
  /// Curved P2 cells: the position of every support point of `dof_handler` (component by
  /// component, the mesh's corner and mid-edge nodes), read by the isoparametric map below.
  dealii::Vector<double> positions;
  std::unique_ptr<dealii::MappingFEField<3, 3, dealii::Vector<double>>> curved;
  std::vector<dealii::Vector<double>> modes;  ///< the FE displacement of each mode
  Eigen::VectorXd frequencies_hz;
  /// 1: the whole mesh. Under mpirun with SolveOptions::field_pieces, the ranks whose pieces of the
  /// mesh these fields (rank 0's, none without cells) are one of (field_pieces.hpp).
  int pieces = 1;

  const dealii::Mapping<3>& mapping() const {
    if (curved) return *curved;
    return straight;
  }
  /// The cell quadrature: Gauss with order + 1 points per direction on straight cells (exact for
  /// the mass matrix); 4 on curved ones (the mass integrand gains the cubic det J: degree 7).
  dealii::QGaussSimplex<3> quadrature() const { return dealii::QGaussSimplex<3>(curved ? 4 : fe.degree + 1); }
};

}  // namespace gearvib::fem
