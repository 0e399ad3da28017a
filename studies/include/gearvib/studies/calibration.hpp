#pragma once
/// \file
/// The FE solids' stiffness on the lumped coordinates, and the FE-calibrated lumped model built
/// from it: the paper's model with the FE's condensed shaft and disc stiffness in place of its
/// own, at lumped cost.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/gear_train.hpp"

namespace gearvib::studies {

/// What the FE solids (shafts and discs, without the lumped springs) put between the lumped
/// coordinates, from fem::Solution::condensed_stiffness.
struct SolidStiffness {
  /// On fem::Solution::coordinates (the hub nodes, engine and load): the teeth nodes condensed
  /// out (no force acts on them but the mesh spring's), then projected so that the rigid-body
  /// motions of each connected set of solids cost exactly nothing.
  Eigen::MatrixXd structure;
  /// Per mesh, m/N: both discs' compliance between their hubs and their teeth nodes along the
  /// line of action, w_pᵀ C_p w_p + w_gᵀ C_g w_g (C the disc's compliance with its hub held),
  /// in series with k_m. 0 without teeth nodes (rim, bore or body coupling).
  std::vector<double> mesh_compliance;
  /// Per body, m/N: its own share of its mesh's compliance (the disc between its hub, held, and
  /// its teeth node; fem::Solution::teeth_compliance holds the one with the body's fitted motion held).
  std::vector<double> disc_compliance;
  /// ‖K R‖ / (‖K_c‖ ‖R‖) of `structure` before the projection (R the rigid-body motions, K_c
  /// the whole condensed stiffness): how far the FE condensation was from exact rigid-body
  /// invariance.
  double rigid_residual = 0.0;
};

/// The solids' stiffness of a solve with SolveOptions::condense. `train` is the scene's
/// (uncalibrated) gear train: body centres, counter-shafts and lines of action. Throws
/// std::invalid_argument when the solve has no condensed stiffness.
SolidStiffness solid_stiffness(const fem::Solution& fe, const lumped::GearTrain& train);

/// The calibration of the lumped model from a solve with SolveOptions::condense (its
/// calibrated_structure, teeth_transfer and teeth_compliance), with the free rotation of each
/// connected set of solids about its axis projected out exactly; `train` the scene's
/// (uncalibrated) gear train. Throws std::invalid_argument when the solve has none.
lumped::Calibration make_calibration(const fem::Solution& fe, const lumped::GearTrain& train, const std::string& origin);

}  // namespace gearvib::studies
