#pragma once
/// \file
/// The physical model derived from a scene: body positions, masses, inertias, lines of action
/// and shaft sections (docs/model.md). Constant input to assemble().

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/timoshenko.hpp"

namespace gearvib::lumped {

/// One rigid gear body with its 6 coordinates at `centre`.
struct Body {
  std::string name;           ///< `pinion1`, `gear1`, …
  Eigen::Vector3d centre;     ///< m
  double mass = 0.0;          ///< kg, the disc alone (shaft halves are added in assemble())
  Eigen::Vector3d inertia;    ///< I_x, I_y, I_z about the centre, kg m²
  double pitch_radius = 0.0;  ///< m
  double outer_radius = 0.0;  ///< m
  double inner_radius = 0.0;  ///< m
  double face_width = 0.0;    ///< m
  int teeth = 0;
  Bearing bearing;
};

/// One gear pair: the spring k_m w wᵀ between bodies 2i (pinion) and 2i+1 (gear).
struct MeshPair {
  int gamma = 1;              ///< +1 cw, −1 ccw
  double stiffness = 0.0;     ///< k_m, N/m
  Eigen::Vector3d direction;  ///< d_i, unit vector from pinion centre to gear centre
  Eigen::Vector3d normal;     ///< n_i, unit line of action
  Eigen::Vector3d pitch_point;  ///< P_i, m
  Eigen::Matrix<double, 12, 1> coupling;  ///< w_i: δ_i = w_i · {u_p, u_g} + e_i
};

/// One counter-shaft from gear i (body 2i+1) to pinion i+1 (body 2i+2).
struct Shaft {
  ShaftModel model = ShaftModel::timoshenko;
  int elements = 1;
  double length = 0.0;        ///< m
  double outer_radius = 0.0;  ///< m
  double inner_radius = 0.0;  ///< m
  double density = 0.0;       ///< kg/m³
  BeamSection section;
  /// Mass of the whole shaft, kg.
  double mass() const { return density * section.area * length; }
};

/// Engine or load inertia on its torsional spring.
struct Inertia {
  double inertia = 0.0;    ///< kg m²
  double stiffness = 0.0;  ///< N m/rad
};

/// The lumped model's physical data for n meshes.
struct GearTrain {
  std::vector<Body> bodies;    ///< 2n: pinion i at 2(i−1), gear i at 2(i−1)+1 (0-based)
  std::vector<MeshPair> meshes;  ///< n
  std::vector<Shaft> shafts;     ///< n − 1
  Inertia engine, load;
  /// The scene's FE-calibrated stiffness (calibration.hpp), or none: with it every shaft has two
  /// nodes, its stiffness is `structure`, and each mesh's `stiffness` is already k_eff.
  std::shared_ptr<const Calibration> calibration;

  int n_meshes() const { return static_cast<int>(meshes.size()); }
  int n_rigid_shafts() const;
};

/// Builds the model of a valid scene (validation_error(scene) == ""); throws
/// std::invalid_argument with that sentence otherwise. With a calibration, every counter-shaft
/// is elastic (a quasi-rigid one one two-node element; a Timoshenko one keeps its elements and
/// stations), its stiffness between its bodies the calibration's, and each mesh stiffness
/// k_eff,i = 1 / (1/k_m,i + c_i).
/// The scene's `[effective]` factors: applied (the lumped model) or ignored (the FE model's
/// springs, which are the stiffnesses as written).
enum class EffectiveStiffness { applied, ignored };
GearTrain make_gear_train(const Scene& scene, EffectiveStiffness effective = EffectiveStiffness::applied);

}  // namespace gearvib::lumped
