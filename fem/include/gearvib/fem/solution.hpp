#pragma once
/// \file
/// What a modal solve of the FE problem gives (Solution), its fields grouped by the stage of the
/// solve that fills them, and the typed reasons a solve is `inaccurate` (SolverWarning).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gearvib/core/status.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::fem {

/// Seconds and peak resident memory of each stage.
struct StageCost {
  std::string stage;
  double seconds = 0.0;
  double peak_rss_mb = 0.0;  ///< the process's peak resident memory at the stage's end
};
/// The process's peak resident memory so far, MB (getrusage), for StageCost.
double peak_rss_mb();

struct Discretisation;  // deal.II state behind write_vtu()

/// One reason a solve is `inaccurate`, as facts: what kind, which mode or body, the value found
/// and the limit it misses. to_string(warning, solution) makes the sentence; nothing decides on
/// that text.
struct SolverWarning {
  enum class Kind {
    volumetric_locking,  ///< mesh group `group` has poisson_ratio `value`, at or above `limit` for the element order
    cluster_continues,   ///< a cluster of close modes may continue past the `value` modes computed
    few_converged,       ///< only `value` flexible modes converged below the computed band
    rigid_count,         ///< `value` rigid-body modes where the structure has `limit`
    far_shift,           ///< σ = `value` lies more than 10× below the highest mode found, `limit`; `suggested` the default shift
    frequency_digits,    ///< mode `mode` keeps only `value` significant digits, fewer than `limit`
    residual,            ///< the largest relative residual `value` is above `limit`
    orthogonality,       ///< the M-orthogonality error `value` is above `limit`
    rigid_residual       ///< the deflated rigid-body modes leave a relative K R of `value`, above `limit`
  };
  Kind kind = Kind::residual;
  int mode = -1;   ///< 0-based, rigid-body modes counted (frequency_digits), else −1
  int group = -1;  ///< the mesh group (volumetric_locking), else −1
  double value = 0.0, limit = 0.0, suggested = 0.0;
};

struct Solution {
  // --- The outcome.
  Status status = Status::failed;
  std::string message;  ///< why it failed, or the warnings' sentences joined
  /// Each reason the status is `inaccurate`.
  std::vector<SolverWarning> warnings;
  std::vector<StageCost> costs;  ///< per stage, in the order they ran

  // --- The problem as the solve saw it (setup: the grid, the ties, the numbering).
  int order = 2, n_cells = 0, n_nodes = 0;
  bool curved = false;     ///< curved (isoparametric P2) cells, else straight-sided
  std::vector<std::string> group_names;
  int n_fe_dofs = 0;       ///< displacement coordinates of the continuum
  int n_constrained = 0;   ///< of those, tied to reference nodes or clamped
  int n_dofs = 0;          ///< coordinates the eigensolver sees (unconstrained + extra)
  int expected_rigid = -1;
  /// The first of the 6 coordinates of each teeth node among Problem::extra (per
  /// Problem::teeth_nodes, empty without them).
  std::vector<int> teeth_node_offset;

  // --- The assembly.
  std::vector<double> body_mass;   ///< kg, of each group's solid as the FE integrates it
  /// Under mpirun, the assembly's split: each rank's solved rows, the cells it integrated, and
  /// the cells integrated on two or more ranks (along the subdomains' interfaces). Empty on one
  /// process.
  std::vector<int> rows_per_rank;
  std::vector<long long> cells_per_rank;
  long long cells_on_several_ranks = 0;
  /// With SolveOptions::keep_matrices: K and M of the solved coordinates (n_dofs × n_dofs), in
  /// the order of the eigenvectors the solve used.
  Eigen::SparseMatrix<double> stiffness, mass;

  // --- The factor of K − σM and the eigen-solve on it.
  double shift = 0.0;      ///< σ, rad²/s²
  /// What solved the modes: the eigensolver and the factor ("thick-restart block Lanczos (8
  /// right-hand sides per solve) + CHOLMOD supernodal Cholesky", …).
  std::string solver;
  int ranks = 1;           ///< MPI ranks that factored and solved (gearvib/fem/mpi.hpp)
  /// Each process's peak resident memory by the end of the solve, MB, in rank order (one entry on
  /// one process; every MPI rank, also when the dense solve ran on rank 0 alone).
  std::vector<double> peak_rss_mb_per_rank;
  /// Values stored in the factor of K − σM (its fill: MUMPS's INFOG(29) over all ranks, or
  /// CHOLMOD's supernodes; 0 for the dense solve).
  double factor_entries = 0.0;
  /// Modes: `n_asked` flexible ones asked for (SolveOptions::modes); `n_requested` the Lanczos
  /// iteration was set for (the expected rigid-body modes and a margin of max(4, n_asked/5)
  /// added, so that a cluster at the top is not cut); `n_converged` of those converged.
  int n_asked = 0, n_requested = 0, n_converged = 0, n_operator_applications = 0;
  bool rigid_deflated = false; ///< the rigid-body modes were deflated (SolveOptions)
  double rigid_residual = 0.0; ///< ‖K R‖_F / (‖K‖₁ ‖R‖_F) of the deflated rigid modes R

  // --- The modes reported (the rigid ones, the flexible ones asked for, the rest of a cluster).
  Eigen::VectorXd eigenvalues;     ///< rad²/s², ascending: rigid-body modes, then flexible
  Eigen::VectorXd frequencies_hz;  ///< 0 for rigid-body modes
  int n_rigid = 0;
  Eigen::MatrixXd vectors;  ///< with SolveOptions::keep_matrices: the modes on `stiffness`, `mass` (n_dofs × modes, M-normalised)

  // --- Their accuracy.
  double max_residual = 0.0;   ///< max ‖Kφ − λMφ‖ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖)
  Eigen::VectorXd residuals;   ///< that relative residual of each mode
  /// Per mode a bound on |λ − λ_exact| (rad²/s²), λ_exact an eigenvalue of the assembled pencil
  /// (K, M) of the solved coordinates: from the residual in the (K − σM)⁻¹ norm, linear or over
  /// the spectral gap to the computed neighbours (Kato–Temple), plus the rounding of the
  /// Rayleigh quotient. It bounds the algebraic error of the solve, not the discretization's.
  Eigen::VectorXd eigenvalue_bounds;
  /// Significant digits claimed for each flexible frequency, −log10(bound / 2λ + 2ε) in [0, 15.4]
  /// (0 for rigid-body modes), and their least over the flexible modes (16 when none).
  Eigen::VectorXd digits;
  double min_digits = 16.0;
  double orthogonality = 0.0;  ///< max |ΦᵀMΦ − I|
  /// The tolerances the solve was checked against (SolveOptions), for reports.
  double residual_tolerance = 1e-8, orthogonality_tolerance = 1e-8, min_digits_required = 6.0;

  // --- The condensation (with SolveOptions::condense).
  /// The stiffness of the elastic solids alone (the extra springs taken out) condensed
  /// statically onto the extra coordinates, extra × extra, symmetric: for two reference nodes on
  /// one shaft, the 12 × 12 stiffness between them: K_ee − K_ei K_ii⁻¹ K_ie minus the springs,
  /// from the factor of K − σM with iterative refinement (no mass left in it). Its rows and
  /// columns are Problem::extra: `coordinates`, then 6 per teeth node (`teeth_node_offset`).
  Eigen::MatrixXd condensed_stiffness;
  /// With meshes: the FE stiffness on the lumped coordinates (each body's coordinates its fitted
  /// rigid motion, as `fitted`, a distributing RBE3-type definition that adds no stiffness):
  /// everything but the mesh springs (solids, bearings, engine and load springs), on
  /// `coordinates`, from the constrained static condensation.
  Eigen::MatrixXd calibrated_structure;
  /// Per body (as Problem::references), about the node its mesh acts on (its teeth node, or its
  /// only node): with the lumped coordinates held, its static motion per unit motion of its body's
  /// coordinates (6 × 6, teeth_transfer) and its compliance (6 × 6, m/N, rad/(N m)…, teeth_compliance).
  std::vector<Eigen::Matrix<double, 6, 6>> teeth_transfer, teeth_compliance;
  /// Per body (as Problem::references), 6 × 6: its disc's compliance between its hub node (where
  /// the bearings, the shaft and the engine or load spring act) and its fitted motion; 0 where
  /// the coupling ties the whole disc to one node. Empty without the calibration.
  std::vector<Eigen::Matrix<double, 6, 6>> hub_compliance;
  /// How far the per-mesh form is from the exact condensation of all meshes at once: the largest
  /// |b_iᵀ C b_j| / √(b_iᵀ C b_i b_jᵀ C b_j) between meshes and the largest share of a mesh's
  /// effective vector on bodies other than its own two (both 0 when exact).
  double gear_mesh_cross_compliance = 0.0, gear_mesh_vector_leak = 0.0;
  /// The largest relative residual of the calibration's static solves (the refinement's floor).
  double calibration_residual = 0.0;

  // --- The fields and the fitted body motions.
  /// Per mode the rigid-body motion of each body fitted to its displacement field (mass-weighted
  /// least squares about the body centre), with the engine and load rotations: rows labelled
  /// as `coordinates` (the lumped model's full coordinates: Problem::extra without the mesh
  /// nodes'), columns the modes.
  std::vector<lumped::Coordinate> coordinates;
  Eigen::MatrixXd fitted;
  /// Share of each mode's kinetic energy in each group's solid (groups × modes); the rest is
  /// in the engine and load inertias.
  Eigen::MatrixXd group_energy;
  /// Per reference node (body) and mode, the share of the body's kinetic energy that its fitted
  /// rigid motion carries: 1 for a body that moves rigidly, low where it deforms (a hub or
  /// web mode the lumped model cannot have).
  Eigen::MatrixXd body_rigidity;
  std::vector<int> reference_group;  ///< the mesh group of each reference node (row of body_rigidity)
  std::shared_ptr<const Discretisation> fields;  ///< with SolveOptions::keep_fields

  int n_modes() const { return static_cast<int>(eigenvalues.size()); }
};

/// The flexible mode with the fewest digits (Solution::digits) among the first `used` modes (all
/// when `used` < 0), when it keeps fewer than `floor`; nothing otherwise.
std::optional<SolverWarning> digits_warning(const Solution& s, int used, double floor);
/// The sentence of a warning of solution `s` (which gives the names, frequencies and bounds it
/// refers to): "frequency digits: mode N (f Hz) keeps only d significant digits (…), fewer than
/// floor", "max relative residual r above tol", …
std::string to_string(const SolverWarning& warning, const Solution& s);

}  // namespace gearvib::fem
