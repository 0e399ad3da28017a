#pragma once
/// \file
/// The lumped model against the FE model of the same scene: both solved, their modes
/// correlated on the lumped coordinates, and each failed pair and unpaired FE mode explained.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/assumptions.hpp"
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
  /// Receives one line per stage of both models (nothing when empty).
  std::function<void(const std::string&)> progress;
  /// Throws io::InputError naming the field (`CorrelationOptions::mac_floor`, …) when one is out
  /// of range.
  void validate() const;
};

/// One component that a failed lumped mode loads: its share of the mode's strain energy, and
/// the assumption of the two models that differs there, when one does.
struct Cause {
  std::string component, direction;
  double strain_energy_share = 0.0;
  std::string suspect;  ///< the differing assumption it points to ("" none)
  /// For a counter-shaft direction: its FE / lumped stiffness (Comparison::stiffness; 0 where the
  /// lumped shaft is rigid). For a bearing of a body on a quasi-rigid shaft: the FE shaft's
  /// bending (radial) or tilt stiffness over this bearing's, the springs in series.
  std::optional<double> ratio;
  std::string detail;  ///< the numbers behind `ratio`, as a phrase ("" none)
};

/// What compare_models() found.
struct Comparison {
  std::string scene_path;  ///< the scene, for messages and reports
  std::string mesh_name;   ///< fem::mesh_description()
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
  std::vector<std::vector<Cause>> causes; ///< per pair (Correlation::pairs): empty when it passed
  /// The suspects of the failed and not-checked modes, each with how many modes it explains
  /// (its modes' largest strain-energy share), most first.
  std::vector<std::pair<std::string, int>> cause_ranking;
  std::vector<int> fe_requests;   ///< flexible modes asked of each FE solve, in order
  bool fe_capped = false;         ///< the request was the user's cap (ComparisonOptions::fe_modes)
  int fe_modes_needed = 0;        ///< estimated flexible FE modes to reach the band (when short)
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
