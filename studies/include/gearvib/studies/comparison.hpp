#pragma once
/// \file
/// The lumped model against the FE model of the same scene: both solved, their modes
/// correlated on the lumped coordinates, and each failed pair and unpaired FE mode explained.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/assumptions.hpp"
#include "gearvib/studies/attribution.hpp"
#include "gearvib/studies/calibration.hpp"
#include "gearvib/studies/diagnosis.hpp"

namespace gearvib::studies {

/// Options of compare_models().
struct ComparisonOptions {
  compare::CorrelationOptions correlation;  ///< floor, tolerance, band, cluster gap
  lumped::ModalOptions lumped;              ///< the lumped solve and its health tolerances
  /// The FE solve and its health tolerances; its `modes` is set by `fe_modes` below.
  fem::SolveOptions fe;
  /// FE flexible modes: 0 sizes the request to reach the band × (1 + tolerance) (at least the
  /// scene's [fem] modes) and solves again with more when it falls short; > 0 is a cap the user
  /// chose, solved once.
  int fe_modes = 0;
  int max_auto_modes = 400;  ///< the automatic request stops here
  int max_solves = 3;        ///< FE solves the automatic request may take
  DiagnosisOptions diagnosis;               ///< thresholds of the reasons
  /// The calibrated model's verdict covers the lumped modes whose FE partner keeps at least this
  /// body_rigidity in every gear body (static condensation holds no disc mode).
  double calibrated_rigidity = 0.9;
  /// Receives one line per stage of both models (nothing when empty).
  std::function<void(const std::string&)> progress;
  /// Throws io::InputError naming the field (`CorrelationOptions::mac_floor`, …) when one is out
  /// of range.
  void validate() const;
};

/// One component that a failed lumped mode loads: its share of the mode's strain energy, and
/// the assumption of the two models that differs there, when one does.
struct Cause {
  Component component;
  Direction direction = Direction::axial;
  double strain_energy_share = 0.0;
  std::string suspect;  ///< the differing assumption it points to, as a phrase for the writers ("" none)
  std::optional<Component> suspected;  ///< the component of that assumption
  /// For a counter-shaft direction: its FE / lumped stiffness (Comparison::stiffness; 0 where the
  /// lumped shaft is rigid). For a bearing of a body on a quasi-rigid shaft: the FE shaft's
  /// bending (radial) or tilt stiffness over this bearing's, the springs in series.
  std::optional<double> ratio;
  std::string detail;  ///< the numbers behind `ratio`, as a phrase ("" none)
};

/// One lumped mode's Δf against its FE partner, split at the FE-calibrated model (the same
/// masses, the FE solids' condensed stiffness): (f_paper − f_FE)/f_FE = stiffness + remainder.
struct DeltaSplit {
  /// (f_paper − f_calibrated) / f_FE: what the FE solids' stiffness changes (shafts, discs in
  /// series with the meshes).
  double stiffness = std::numeric_limits<double>::quiet_NaN();
  /// (f_calibrated − f_FE) / f_FE: what static condensation cannot hold: disc inertia and disc
  /// modes, the shafts' distributed mass.
  double remainder = std::numeric_limits<double>::quiet_NaN();
  int paper_mode = -1, calibrated_mode = -1;  ///< flexible-mode indices, −1 when unmatched
  bool known() const { return paper_mode >= 0 && calibrated_mode >= 0 && stiffness == stiffness; }
};

/// The FE-calibrated lumped model of a comparison and its own verdict against the FE.
struct CalibratedModel {
  SolidStiffness solids;           ///< from the FE's condensed stiffness
  lumped::Calibration calibration; ///< what `calibrated_stiffness.toml` holds
  lumped::System system;           ///< the scene's lumped model with the calibration
  lumped::ModalResult modes;
  /// Against the FE modes, with the comparison's options and band.
  compare::Correlation correlation;
  std::vector<DeltaSplit> split;          ///< per correlation pair
  std::vector<double> partner_rigidity;   ///< per pair: least body_rigidity of its FE partner (or nearest) mode, NaN none
  std::vector<bool> judged;               ///< per pair: partner_rigidity ≥ calibrated_rigidity (or no partner: judged, and failed)
  double rigidity_floor = 0.9;  ///< ComparisonOptions::calibrated_rigidity
  bool pass = false;         ///< rigid counts agree and every judged pair passes
  double band_max_hz = 0.0;  ///< the highest judged lumped mode
  std::string summary;
  double seconds = 0.0;      ///< condensation post-processing, calibrated solve and correlation
};

/// One thing to do about the failed modes, ranked by the Δf it would remove (measured by the
/// attribution, never argued).
struct NextStep {
  enum class Action {
    use_fe_stiffness,  ///< a component whose FE stiffness moves its modes: calibrate it
    refine_shaft,      ///< a Timoshenko shaft refined: more modes pass
    disc_modes         ///< modes the remainder carries: the FE partner's discs deform
  };
  Action action = Action::use_fe_stiffness;
  Component component;          ///< the component (disc_modes: the deforming body, index −1 when none)
  std::vector<int> modes;       ///< the failed lumped modes it concerns (1-based, as printed)
  double delta = 0.0;           ///< the largest |Δf| / f_FE it removes among them
  double ratio_min = 0.0, ratio_max = 0.0;  ///< FE / lumped along those modes (0 when none)
  /// For a counter-shaft: the free span between its bodies' facing hub faces, and the lumped
  /// length (mid-plane to mid-plane), m.
  double free_span = 0.0, lumped_length = 0.0;
  bool shaft_end = false;  ///< for a hub path: an elastic counter-shaft's end acts on the hub too
  int elements = 0, passed = 0, passed_before = 0, judged = 0;  ///< refine_shaft
  bool finds_partners = false;  ///< refine_shaft: `modes` are failed modes that then find an FE partner
};

/// What compare_models() found.
struct Comparison {
  std::string scene_path;  ///< the scene, for messages and reports
  std::string mesh_name;   ///< fem::mesh_description()
  std::string fe_fingerprint;  ///< fem::fingerprint() of the FE problem solved
  lumped::Scene scene;
  lumped::System system;
  lumped::ModalResult lumped;
  lumped::ModalOptions lumped_options;
  fem::Solution fe;  ///< empty (status failed, no modes) when the lumped solve failed
  double lumped_seconds = 0.0, fe_seconds = 0.0;  ///< wall time of each model, mesh included for the FE
  Eigen::MatrixXd weight;  ///< lumped mass on the FE's fitted coordinates (diagonal)
  compare::CorrelationOptions options;
  compare::Correlation correlation;       ///< empty unless complete()
  std::vector<std::string> unpaired_why;  ///< per unpaired FE mode (Correlation::unpaired_fe)
  std::vector<Assumption> assumptions;    ///< both models, component by component
  std::vector<StiffnessComparison> stiffness;  ///< each counter-shaft in both models (FE condensed)
  /// Per mesh, m/N: both discs' compliance between their fitted motion and their teeth along the
  /// line of action, in series with k_m (1/k_eff − 1/k_m of the mesh's `stiffness` entry).
  std::vector<double> mesh_disc_compliance;
  std::vector<std::vector<Cause>> causes; ///< per pair (Correlation::pairs): empty when it passed
  std::vector<DeltaSplit> split;          ///< per pair (Correlation::pairs)
  CalibratedModel calibrated;             ///< empty unless complete()
  /// Each FE component substituted into the paper's model alone (empty for a calibrated scene or
  /// without the calibration); its pairs as `correlation.pairs`.
  Attribution attribution;
  std::vector<NextStep> next_steps;  ///< most Δf removed first; empty when every mode passes
  /// The suspects of the failed and not-checked modes, each with how many modes it explains
  /// (its modes' largest strain-energy share), most first.
  std::vector<std::pair<std::string, int>> cause_ranking;
  std::vector<int> fe_requests;   ///< flexible modes asked of each FE solve, in order
  bool fe_capped = false;         ///< the request was the user's cap (ComparisonOptions::fe_modes)
  int fe_modes_needed = 0;        ///< estimated flexible FE modes to reach the band (when short)
  /// FE modes (rigid counted) the comparison uses: those up to the band × (1 + tolerance) (a
  /// mode above only shows that the band is reached); the numerical health judges these, not
  /// the ones computed beyond, which lie far from the shift and converge least.
  int fe_modes_used = 0;
  /// Both solves produced modes (neither status is failed), so the correlation exists.
  bool complete() const { return lumped.status != Status::failed && fe.status != Status::failed; }
};

/// Solves the lumped model of `scene` and its FE model (the mesh from [fem] mesh_file or
/// generated), correlates the modes on the FE's fitted coordinates with the lumped masses as
/// weight, and adds to every failed pair where the shapes differ most and what its nearest FE
/// mode is (explain_fe_mode()). A failed solve is a status in the result, not an exception;
/// bad input (scene, mesh, options) throws io::InputError.
Comparison compare_models(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& options);

}  // namespace gearvib::studies
