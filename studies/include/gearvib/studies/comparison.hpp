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
#include "gearvib/studies/diagnosis.hpp"

namespace gearvib::studies {

/// Options of compare_models().
struct ComparisonOptions {
  compare::CorrelationOptions correlation;  ///< floor, tolerance, band, cluster gap
  lumped::ModalOptions lumped;              ///< the lumped solve and its health tolerances
  /// The FE solve and its health tolerances; its `modes` is replaced by the scene's [fem] modes.
  fem::SolveOptions fe;
  DiagnosisOptions diagnosis;               ///< thresholds of the reasons
  /// Receives one line per stage of both models (nothing when empty).
  std::function<void(const std::string&)> progress;
  /// Throws io::InputError naming the field (`CorrelationOptions::mac_floor`, …) when one is out
  /// of range.
  void validate() const;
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
