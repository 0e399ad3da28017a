#pragma once
/// \file
/// Parameter studies: 1-D or 2-D sweeps of numeric scene keys with natural frequencies (tracked
/// by MAC), peak mesh forces and mesh powers in a band, or the peak of any output.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::lumped {

/// One swept key and its values.
struct SweepParameter {
  std::string path;            ///< e.g. `mesh[3].position_angle`
  std::vector<double> values;
};

/// Options of sweep().
struct SweepOptions {
  std::vector<SweepParameter> parameters;  ///< one or two; the first is the outer loop
  /// `frequencies`, `peak_force:I`, `power:I`, `power` (Σ_i P_m,i), `peak:OUTPUT` (any
  /// parse_output() spec), with meshes 1-based.
  std::vector<std::string> measures;
  double band_from = 1000.0, band_to = 3000.0, band_step = 2.0;  ///< Hz, for response measures
  Axis axis = Axis::excitation;
  int excite = -1;               ///< 0-based mesh, −1 all
  std::vector<int> harmonics;    ///< only these harmonics (empty: all)
  bool unit_error = false;       ///< |e| = 1 m; harmonic 1 on meshes without error tables
  std::optional<double> damping; ///< ζ, else the scene's
  int n_frequencies = 0;         ///< `frequencies`: the lowest this many flexible modes (0: all)
  int threads = 0;               ///< worker threads (0: all cores)
  ResponseMethod method = ResponseMethod::modal;
  /// When the inner (or only) parameter moves one mesh spring and nothing needs the shapes
  /// (modal response, no tracked frequencies): each point's modes by a rank-one update of the
  /// modes without that spring, O(n²) instead of a dense O(n³) solve, the same to rounding
  /// (docs/benchmarks.md). false solves every point densely.
  bool rank_one_updates = true;
};

/// Seconds spent per stage, summed over threads.
struct SweepTiming {
  double model = 0.0, eigen = 0.0, response = 0.0, reduction = 0.0;
};

/// The result table: one row per point (2-D: the first parameter outer), the parameter
/// values first, then the measures' columns.
struct SweepResult {
  std::vector<std::string> columns;
  Eigen::MatrixXd table;
  int n_failed = 0;            ///< points whose scene was invalid or whose solve failed (NaN rows)
  std::string first_failure;   ///< the reason of the first one
  SweepTiming timing;
  double wall_seconds = 0.0;
  /// The instruction set the response kernel ran on, chosen at run time for this CPU: "x86-64",
  /// "avx2+fma" or "avx512" (docs/benchmarks.md, "Runtime dispatch").
  std::string kernel;
  /// With response measures: the modes of the scene as given (before any --set) that hold mesh
  /// strain energy and that the band does not reach (modes_outside()).
  std::vector<MeshMode> not_reached;
  /// Points whose modes came by a rank-one update (SweepOptions::rank_one_updates); the others
  /// were solved densely.
  long modal_updates = 0;
  /// Rigid-body modes of the scene as given: the column f<k>_hz (flexible mode k) is mode
  /// n_rigid + k as gearvib modes numbers it.
  int n_rigid = 0;
};

/// The result as JSON: `columns`, `rows` (one array per point; NaN as null), `n_failed`,
/// `first_failure`, `wall_seconds`, `timing` (thread-seconds per stage), `kernel`,
/// `modal_updates` (points whose modes came by rank-one updates), `rigid_body_modes`, `not_reached` ([{mode (1-based, rigid-body modes counted), hz, mesh_share}]) and `scene`.
std::string sweep_json(const SweepResult& result, const std::string& scene_path);

/// Runs the study on all cores. Only what changes is redone: a transmission-error, damping or
/// teeth key reuses the modes; mesh angles and stiffnesses re-add only the mesh springs, and
/// when the inner parameter moves one mesh's spring its points' modes come by rank-one updates
/// (SweepOptions::rank_one_updates); anything else rebuilds the model. `frequencies` in a 1-D sweep follows each mode across the
/// sweep by mass-weighted MAC and optimal assignment (crossings and veering), so it runs in
/// order on one thread; in 2-D frequencies are sorted. Memory: the table plus one model per
/// thread. `progress(done, total)` is called from the calling thread about 10 times a second.
/// When it throws, the workers stop after their current point and the exception reaches the caller.
/// Throws std::invalid_argument for a bad key, measure or band.
SweepResult sweep(const Scene& scene, const SweepOptions& options,
                  const std::function<void(long, long)>& progress = {});

/// `0:360:1` → 0, 1, …, 360 (the end included when the step reaches it). Throws
/// std::invalid_argument for a malformed range, a zero or wrong-signed step, or > 10⁷ values.
std::vector<double> parse_range(const std::string& text);

}  // namespace gearvib::lumped
