#pragma once
/// \file
/// Error against run time: the FE frequencies on a ladder of element sizes and orders, their
/// Richardson limits, and the lumped model measured against the same limits.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/compare/richardson.hpp"
#include "gearvib/core/status.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::studies {

/// Options of converge() and scene_convergence().
struct ConvergenceOptions {
  std::vector<double> sizes;        ///< element sizes, m; empty: 2, √2 and 1 × the scene's (scene_convergence())
  std::vector<int> orders{1, 2};    ///< element orders, 1 and/or 2
  int modes = 6;                    ///< first flexible modes measured
  int extra_modes = 4;              ///< solved beyond `modes`, so that a mode that moves stays in reach
  compare::PairingOptions pairing;  ///< how each run's modes are matched to the reference run
  int lumped_repeats = 20;          ///< lumped solves averaged for its run time (one takes ~1 ms)
  /// Solve the cheapest run once, untimed, before the ladder (the first solve of a process pays
  /// for loading and initialising the libraries).
  bool warm_up = true;
  fem::SolveOptions fe;             ///< the FE solve and its health tolerances (`modes` is set per run)
  lumped::ModalOptions lumped;      ///< the lumped solve and its health tolerances
  std::function<void(const std::string&)> progress;  ///< progress lines (nothing when empty)
  std::function<void(const std::string&)> warning;   ///< health warnings of each run (nothing when empty)
  /// Throws io::InputError naming the field when a value is out of range.
  void validate() const;
};

/// One rung of the ladder.
struct ConvergenceRun {
  int order = 2;
  double h = 0.0;      ///< the element size asked of the mesher, m
  double h_rep = 0.0;  ///< representative size (mesh volume / cells)^(1/3), m: what Richardson uses
  double seconds = 0.0, peak_mb = 0.0;  ///< wall time (mesh + solve) and peak resident memory
  int dofs = 0, cells = 0;
  compare::ModeSet flexible;      ///< fitted shapes and frequencies of the flexible modes
  std::vector<int> match;         ///< per measured mode: index into `flexible`, −1 without partner
  std::vector<double> match_mac;  ///< its weighted MAC (or cluster subspace MAC); NaN when matched by order
  double max_residual = 0.0, orthogonality = 0.0;
  int n_rigid = 0, expected_rigid = -1;
  std::string name;                   ///< "P2, h = 0.01 m", for messages
  std::vector<std::string> warnings;  ///< numerical health outside its tolerance
  /// The frequency of measured mode `i` in this run, Hz; NaN without partner.
  double frequency_hz(int i) const;
};

/// The lumped model against the limits: its partner of each measured mode.
struct LumpedEstimate {
  int coordinates = 0;
  double seconds = 0.0;         ///< one solve, averaged over ConvergenceOptions::lumped_repeats
  std::vector<double> hz, mac;  ///< per measured mode; NaN without partner
  double max_residual = 0.0, orthogonality = 0.0;
  int n_rigid = 0;
  std::vector<std::string> warnings;
};

/// What a ladder found.
struct Convergence {
  Status status = Status::success;
  std::string message;               ///< why a run failed (status failed)
  std::string source, title;         ///< the scene (or model) and its title
  std::string geometry;              ///< Ladder::geometry
  std::vector<double> sizes;         ///< descending
  std::vector<int> orders;           ///< ascending, unique
  int modes = 0;                     ///< measured modes (the reference run may have fewer)
  /// Rigid-body modes of the reference run: measured mode i (0-based, flexible) is mode
  /// n_rigid + i + 1, as gearvib modes, fem and compare number it.
  int n_rigid = 0;
  int top_order = 2;                 ///< the order whose three finest sizes give the limits
  bool extrapolated = false;         ///< three decreasing representative sizes existed
  bool matched_by_shape = true;      ///< false: no fitted coordinates, modes matched by order
  std::vector<compare::Extrapolation> limits;  ///< per measured mode
  std::vector<std::string> limit_notes;        ///< per mode: the order p, "(assumed)", or why it is a run's value
  /// About the extrapolation itself: an observed order outside what the element allows, a
  /// ladder whose representative sizes barely differ, a size above the scene's thinnest part.
  std::vector<std::string> warnings;
  std::vector<ConvergenceRun> runs;            ///< in ladder order: orders ascending, sizes descending
  std::optional<LumpedEstimate> lumped;
  compare::PairingOptions pairing;
  double lumped_tolerance = 0.0, fe_tolerance = 0.0;  ///< the health tolerances applied
  /// (hz − limit) / limit of measured mode `i` (NaN for NaN).
  double relative_error(double hz, int i) const;
  /// The number of measured mode `i` with the rigid-body modes counted (n_rigid + i + 1).
  int mode_number(int i) const { return n_rigid + i + 1; }
};

/// What a ladder refines.
struct Ladder {
  std::string source, title;
  std::string geometry;  ///< the cells' geometry, for the report ("" when not known)
  /// The FE problem at one element order and size (its mesh made here: it is timed with the solve).
  std::function<fem::Problem(int order, double element_size)> problem;
  /// Weight of the mode matching on the fitted coordinates (the lumped mass). Empty (0 × 0):
  /// the problem has no reference nodes, and the modes are matched by their order.
  Eigen::MatrixXd weight;
  /// The lumped model's flexible modes on the fitted coordinates and what its solve cost.
  struct Lumped {
    compare::ModeSet flexible;
    LumpedEstimate estimate;  ///< everything but hz and mac, which converge() fills
  };
  std::optional<Lumped> lumped;
};

/// Solves every run of the ladder (each order at each size), matches each run's modes to the
/// finest run of the highest order, extrapolates each mode's limit from the three finest sizes
/// of that order (compare::richardson() on the representative sizes; the finest run's value when
/// fewer than three decrease), and places the lumped model's partners against the limits.
/// A failed FE solve stops the ladder with status failed and its message.
Convergence converge(const Ladder& ladder, const ConvergenceOptions& options);

/// Throws io::InputError when `scene` cannot be refined: it names a [fem] mesh_file (one fixed mesh).
void check_convergence_scene(const lumped::Scene& scene, const std::string& scene_path);

/// converge() on the scene's generated mesh (no [fem] mesh_file: io::InputError), with its
/// lumped model. Refuses, before any solve, a size whose mesh cannot fit in memory
/// (fem::check_mesh_fits()). A failed lumped solve is status failed.
Convergence scene_convergence(const lumped::Scene& scene, const std::string& scene_path, const ConvergenceOptions& options);

}  // namespace gearvib::studies
