#pragma once
/// \file
/// Why an FE mode or a pair of modes differs: which body holds the energy, whether it moves
/// rigidly, and where two shapes differ most.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::studies {

/// The thresholds of explain_fe_mode().
struct DiagnosisOptions {
  /// A body takes part in a mode when it holds at least this share of the kinetic energy.
  double energy_share = 0.15;
  /// A taking-part gear body whose fitted rigid motion carries less than this share of its own
  /// kinetic energy deforms (a hub, web or disc mode the rigid gear body cannot have).
  double rigidity = 0.9;
  /// A counter-shaft holding more than this share of the kinetic energy makes the mode a shaft
  /// mode (bending and inertia that the two-node lumping does not represent).
  double shaft_share = 0.3;
  /// Throws io::InputError naming the field when a share lies outside [0, 1].
  void validate() const;
};

/// One sentence on FE mode `mode` (0-based, rigid modes included): the least rigid gear body
/// taking part when it deforms, else the body holding most of the kinetic energy, with its share
/// and how rigidly it moves. With `scene`, a counter-shaft holding the mode says how the lumped
/// model takes that shaft (quasi-rigid, or Timoshenko with k elements).
std::string explain_fe_mode(const fem::Solution& fe, int mode, const DiagnosisOptions& options = {},
                            const lumped::Scene* scene = nullptr);

/// Where two shapes on common coordinates differ most: the body (or rotor) holding the largest
/// share of the w-weighted difference of the w-normalised, sign-aligned shapes, and whether its
/// translations or rotations carry it. `labels` name the coordinates (`pinion1.u_x`, …).
std::string where_shapes_differ(const Eigen::VectorXd& lumped, const Eigen::VectorXd& fe, const Eigen::MatrixXd& w,
                                const std::vector<lumped::Coordinate>& labels);

}  // namespace gearvib::studies
