#pragma once
// The deal.II state of a solved FE model, kept for writing its mode shapes (private header).
#include <vector>

#include <Eigen/Core>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

struct ModeFields {
  explicit ModeFields(int order)
      : fe(dealii::FE_SimplexP<3>(static_cast<unsigned>(order)), 3),
        mapping(dealii::FE_SimplexP<3>(1)) {}
  dealii::Triangulation<3> triangulation;
  dealii::FESystem<3> fe;
  dealii::MappingFE<3> mapping;
  dealii::DoFHandler<3> dof_handler;
  std::vector<dealii::Vector<double>> modes;  ///< the FE displacement of each mode
  Eigen::VectorXd frequencies_hz;
};

}  // namespace gearvib::fem
