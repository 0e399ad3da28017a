#pragma once
/// \file
/// Model updating of the lumped model against its own FE model (`gearvib update`,
/// docs/update.md): factors on the lumped model's stiffnesses (lumped/effective.hpp) fitted to
/// the frequencies of the FE modes that pair with a lumped mode and keep their gear bodies rigid.
///
/// The fit is sensitivity-based least squares in y = ln(factor): residuals w_j (δ_j − clamp(δ_j, ±d)),
/// δ_j = (f_j − f_FE,j) / f_FE,j with a dead band d, derivatives ∂f/∂y_p = x_p φᵀK_pφ / (8π² f) (K linear in every factor, φ mass-normalised,
/// M independent of them), Tikhonov rows α y_p toward the scene's values, Levenberg–Marquardt
/// with the bounds by projection, each mode followed by its shape from one iterate to the next
/// and the FE pairing redone after each converged round.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/core/status.hpp"
#include "gearvib/lumped/effective.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/comparison.hpp"

namespace gearvib::studies {

struct UpdateOptions {
  /// Stiffness key paths to fit (lumped::stiffness_key()); empty: every stiffness of the scene
  /// that is not zero (bearings per direction, meshes, counter-shafts' EA, GJ, EI, engine, load).
  std::vector<std::string> parameters;
  /// α: a factor e (ln x = 1) away from the scene's value weighs as a relative frequency error α.
  double regularisation = 0.01;
  /// Relative frequency differences within ± this are not fitted (the residual is soft-thresholded):
  /// they are of the size of the FE's own error, such as a disc faceted with 24 sides (1.1 % less
  /// inertia), which no stiffness should absorb. 0 fits every difference.
  double deadband = 0.01;
  double min_factor = 0.01, max_factor = 100.0;  ///< bounds on each factor (on the stiffness as written)
  /// Weighted MAC a lumped mode needs to pair with an FE mode for the fit: below the verdict's
  /// floor, so that a mode whose shape the wrong stiffness has mixed is fitted too (its MAC rises
  /// as its frequency comes right); the pairing is redone after each round.
  double mac_floor = 0.8;
  double cluster_gap = 0.02;  ///< as compare::CorrelationOptions::cluster_gap
  double min_rigidity = 0.9;  ///< an FE mode is used when every gear body keeps this rigidity
  double band_max_hz = 0.0;   ///< lumped modes above are not used (0: every one)
  double band_min_hz = 0.0;   ///< lumped modes below are not used (0: none left out)
  std::map<int, double> weights;  ///< per FE mode (1-based, rigid counted, as printed): its weight (default 1)
  int max_iterations = 200;   ///< Levenberg–Marquardt steps over all rounds
  int max_rounds = 6;         ///< re-pairings with the FE modes
  /// A parameter whose sensitivity is below this × the largest is not seen by the modes: it keeps
  /// the scene's value.
  double unseen = 1e-6;
  /// Throws io::InputError naming the field when one is out of range.
  void validate() const;
};

/// One fitted (or kept) stiffness.
struct UpdatedParameter {
  enum class Fate { fitted, on_lower_bound, on_upper_bound, unseen, zero };
  lumped::StiffnessKey key;
  double before = 0.0, after = 0.0;  ///< the stiffness in the lumped model (N/m, N m/rad; shafts EA, GJ, EI)
  double factor = 1.0;               ///< the `[effective]` factor written (on the stiffness as written)
  /// ‖∂r/∂ln x‖ over the modes used, at the scene's values: the relative frequency change per
  /// unit ln x, weighted.
  double sensitivity = 0.0;
  Fate fate = Fate::fitted;
};
const char* to_string(UpdatedParameter::Fate fate);

/// One Levenberg–Marquardt step that was taken (accepted).
struct UpdateIteration {
  int round = 0;
  double cost = 0.0;      ///< Σ r² + α² Σ y²
  double rms = 0.0;       ///< root mean square of the weighted relative frequency residuals
  double damping = 0.0;   ///< μ
  int modes = 0;          ///< modes in the residual
};

/// One FE mode the fit used.
struct UsedMode {
  int fe_mode = 0;  ///< 1-based, rigid counted (as printed)
  double fe_hz = 0.0, weight = 1.0;
  int lumped_before = 0, lumped_after = 0;  ///< its lumped partner, 1-based with the rigid modes (as printed); 0 none
  double before_hz = 0.0, after_hz = 0.0;
  double mac_before = 0.0, mac_after = 0.0;
};

struct Update {
  std::vector<UpdatedParameter> parameters;  ///< in stiffness_keys() order
  std::vector<UpdateIteration> iterations;
  /// Singular values of the weighted sensitivity matrix (modes × fitted parameters) at the
  /// scene's values, largest first.
  Eigen::VectorXd singular_values;
  std::vector<UsedMode> modes;        ///< the modes of the last round
  lumped::Effective effective;        ///< the scene's `[effective]` with the fit's factors
  lumped::System system;              ///< the updated lumped model
  lumped::ModalResult lumped;         ///< its modes
  int solves = 0;                     ///< lumped eigen-solves
  double seconds = 0.0;
  Status status = Status::success;    ///< inaccurate: the fit did not converge
  std::string message;                ///< why the status is not success
};

/// Fits the stiffness factors of `scene`'s lumped model to the flexible modes of `targets`
/// (frequencies, shapes on `coordinates` with their rigidity; the FE's, or another lumped
/// model's) with `weight` the lumped mass on those coordinates for the MAC. A scene with
/// [calibration] or bad options throws io::InputError; numerical trouble is a status.
Update fit_parameters(const lumped::Scene& scene, const compare::ModeSet& targets,
                      const std::vector<lumped::Coordinate>& coordinates, const Eigen::MatrixXd& weight,
                      const UpdateOptions& options);

/// The scene with the update's `[effective]` factors.
lumped::Scene updated_scene(lumped::Scene scene, const Update& update);

/// What `gearvib update` did: the comparison of the scene as read (its FE solve, the verdict
/// before), the fit, and the updated lumped model's verdict against the same FE modes.
struct UpdateRun {
  Comparison before;
  Update update;
  compare::Correlation after;
  /// FE modes (1-based, rigid counted) that a lumped mode passed against before and none passes
  /// against after: what the update made worse, said in every output.
  std::vector<int> regressed;
  double verdict_seconds = 0.0;  ///< the updated model's correlation
};

/// Compares the scene's models (compare_models()), fits its lumped stiffnesses to the FE modes up
/// to the band × (1 + tolerance) (fit_parameters(), the band the comparison's) and correlates the
/// updated lumped model with them. With `from_json`, the FE modes are those a correlation JSON of
/// `gearvib compare` holds: the scene is meshed, not solved, and its FE problem must have the
/// file's fingerprint (fem::fingerprint()). Bad input throws io::InputError.
UpdateRun update_model(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& compare_options,
                       UpdateOptions options, const std::string& from_json = "");

}  // namespace gearvib::studies
