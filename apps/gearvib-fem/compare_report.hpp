#pragma once
// What `gearvib compare` found, and its writers: a text table, JSON, and the report folder
// (report.html with the plots inline, report.md beside the same SVG files, CSV and JSON).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::app {

struct CompareRun {
  std::string scene_path, mesh_name;
  lumped::Scene scene;
  lumped::System system;
  lumped::ModalResult lumped;
  fem::Solution fe;
  double lumped_seconds = 0.0, fe_seconds = 0.0;
  Eigen::MatrixXd weight;
  compare::CorrelationOptions options;
  compare::Correlation correlation;
  std::vector<std::string> unpaired_why;  ///< per unpaired FE mode
};

/// The lumped modes (rigid-body modes included) on `coordinates`, a subset of the full
/// coordinates named by label (the FE model's: no inner shaft nodes), expanded with T.
compare::ModeSet lumped_mode_set(const lumped::System& system, const lumped::ModalResult& modes,
                                 const std::vector<lumped::Coordinate>& coordinates);

/// Numerical-health warnings of the lumped solve (residual, orthogonality above 1e-10, fewer
/// than 6 digits), of an FE solve (residual, orthogonality above 1e-8, status, rigid-body count
/// against the structure's), and of both models of a compare run (with their rigid counts).
std::vector<std::string> lumped_health_warnings(const lumped::ModalResult& modes);
std::vector<std::string> fe_health_warnings(const fem::Solution& fe);
std::vector<std::string> health_warnings(const CompareRun& run);
std::string correlation_table(const CompareRun& run);
std::string correlation_json(const CompareRun& run);
/// Creates `dir` if needed; refuses a file, or a folder holding one of `inputs`.
void prepare_report_folder(const std::string& dir, const std::vector<std::string>& inputs);
void write_report(const CompareRun& run, const std::string& dir);

}  // namespace gearvib::app
