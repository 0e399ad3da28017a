#pragma once
/// \file
/// Attribution by substitution: each component of the FE model put into the lumped model on its
/// own, the lumped model solved again and each paper mode followed by its shape, so that every
/// mode's Δf is split into what each component moves (docs/compare.md, "Attribution").
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/assumptions.hpp"

namespace gearvib::studies {

/// One component in both models, on the full coordinates of the paper's lumped model (inner
/// shaft stations included): its lumped stiffness and the FE's in its place.
struct ComponentSubstitution {
  Component component;
  Eigen::MatrixXd lumped, fe;  ///< n_full × n_full
  /// A quasi-rigid counter-shaft whose rigid link the substitution replaces (−1 none): its
  /// bodies move apart in the substituted model.
  int unlocked_shaft = -1;
  /// The coordinates the ratio along a mode is taken on (a shaft: its two bodies, the inner
  /// stations condensed out; a hub path: its body, the other coordinates held); empty: all.
  std::vector<int> rows;
  bool others_held = false;  ///< the ratio on `rows` with the other coordinates held, not condensed out
  bool lumped_rigid = false;  ///< the lumped model makes the component rigid: it has no ratio
};

/// What one substitution does to one paper mode.
struct ComponentDelta {
  Component component;
  /// FE / lumped stiffness along the paper mode's own deformation: φᵀK_FE φ / φᵀK_L φ on the
  /// component's coordinates (its inner stations condensed out); none where the lumped component
  /// is rigid or the mode does not load it.
  std::optional<double> ratio;
  /// (f_paper − f_substituted) / f_FE: the part of the mode's Δf this component carries (NaN
  /// when the substituted model has no mode of that shape).
  double delta = std::numeric_limits<double>::quiet_NaN();
  int elements = 0;  ///< for a mass-distribution substitution: the elements of the refined shaft
};

/// One paper mode's attribution.
struct ModeAttribution {
  std::vector<ComponentDelta> stiffness;  ///< one per stiffness substitution, largest |delta| first
  /// delta_stiffness − Σ stiffness[].delta (the deltas that are NaN taken as 0).
  double interaction = std::numeric_limits<double>::quiet_NaN();
  /// Each Timoshenko counter-shaft refined (a lumped-only substitution): its mass at more
  /// stations. Also for a pair without an FE partner, its delta then a fraction of f_paper.
  std::vector<ComponentDelta> mass_distribution;
};

/// What attribute() needs of a comparison.
struct AttributionInput {
  const lumped::GearTrain* train = nullptr;  ///< the paper's train (uncalibrated)
  const lumped::System* system = nullptr;    ///< its assembled model
  const lumped::ModalResult* modes = nullptr;
  const fem::Solution* fe = nullptr;         ///< with SolveOptions::condense
  const Eigen::MatrixXd* solids = nullptr;   ///< SolidStiffness::structure, on fe->coordinates
  const lumped::Calibration* calibration = nullptr;
  const compare::Correlation* correlation = nullptr;  ///< paper against FE
  const Eigen::MatrixXd* weight = nullptr;             ///< the lumped mass on fe->coordinates
  lumped::ModalOptions options;
  compare::CorrelationOptions criteria;  ///< the comparison's (the refined shafts are judged by them)
};

/// How a mode is followed from the paper's model into a substituted one: weighted MAC ≥ 0.5 on
/// the bodies' coordinates, 0.1 × |ln(f / f_paper)| added to the cost (a mode a decade away
/// can match the bodies' motion as well), the comparison's cluster gap.
inline compare::PairingOptions following(double cluster_gap) { return {0.5, cluster_gap, 0.0, 0.1}; }

/// A Timoshenko counter-shaft refined, the model judged against the FE as the paper's is.
struct ShaftRefinement {
  Component component;
  int elements = 0;
  int passed = 0;  ///< pairs that pass with it (the paper's: Correlation::pairs that pass)
  int paired = 0;  ///< pairs with an FE partner
  int judged = 0;  ///< pairs judged (its lumped modes in the band)
  /// The paper's modes (flexible index) without an FE partner whose refined mode has one.
  std::vector<int> finds_partner;
};

struct Attribution {
  std::vector<ComponentSubstitution> substitutions;
  /// Per correlation pair; `stiffness` empty where the pair has no FE partner.
  std::vector<ModeAttribution> pairs;
  std::vector<ShaftRefinement> refinements;
  int solves = 0;                      ///< lumped eigen-solves
  double seconds = 0.0;
};

/// Per body, its bearing path in both models per direction (axial, radial, tilt): the lumped
/// bearings, and the FE's, the same bearings in series with the disc between its hub node and
/// its fitted motion (fem::Solution::hub_compliance). Empty without that compliance.
std::vector<StiffnessComparison> bearing_path_stiffness(const lumped::GearTrain& train, const fem::Solution& fe);

/// Every stiffness substitution (counter-shafts, meshes, bodies' hub paths) and each Timoshenko
/// shaft's mass refinement, solved and followed for every pair of `correlation` with an FE
/// partner; `delta_stiffness` per pair is the comparison's split (DeltaSplit::stiffness).
Attribution attribute(const AttributionInput& in, const std::vector<double>& delta_stiffness);

}  // namespace gearvib::studies
