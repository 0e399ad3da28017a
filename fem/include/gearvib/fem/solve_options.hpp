#pragma once
/// \file
/// What a modal solve of the FE problem is asked for: the modes, the shift, the eigensolver and
/// the tolerances its result is checked against.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gearvib::fem {

struct SolveOptions {
  int modes = 30;      ///< flexible modes wanted (more are returned when a cluster continues)
  double shift = 0.0;  ///< σ in rad²/s², < 0; 0 picks −(0.2 · 2π f_estimate)²
  /// For free elastic bodies (no reference nodes, springs or clamps): take the rigid-body modes
  /// of each connected piece out of the Lanczos operator and report them exactly (K R is checked
  /// to vanish); false lets Lanczos find them like any other mode.
  bool deflate_rigid_bodies = true;
  /// Above this max relative residual ‖Kφ − λMφ‖ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖) the solve is `inaccurate`.
  double residual_tolerance = 1e-8;
  /// Above this max |ΦᵀMΦ − I| the solve is `inaccurate`.
  double orthogonality_tolerance = 1e-8;
  /// Above this ‖K R‖_F / (‖K‖₁ ‖R‖_F) the deflated rigid-body modes R are not rigid: `inaccurate`.
  double rigid_residual_tolerance = 1e-10;
  /// Below this many significant digits claimed on a flexible frequency (Solution::digits) the
  /// solve is `inaccurate`, with a warning naming the mode.
  double min_digits = 6.0;
  /// Keep the assembled K and M of the solved coordinates in Solution::stiffness and ::mass
  /// (for an independent solve of the same pencil, as the stability suite does).
  bool keep_matrices = false;
  /// Keep the mode fields on the FE mesh (Solution::fields, for write_vtu() and the report's
  /// pictures). Without them the solve fits the bodies' motions from the modes as the eigensolver
  /// gives them, and no process builds the fields on the whole mesh.
  bool keep_fields = true;
  /// With keep_fields under mpirun: the fields in one piece of the mesh per rank, kept by the
  /// ranks, for write_vtu() of a .pvtu; no process gathers the modes or holds the whole fields.
  /// Solution::fields is then rank 0's piece, which serves write_vtu() of a .pvtu alone, until the
  /// next solve (whose fit replaces the ranks' pieces).
  bool field_pieces = false;
  /// Also condense the structure's stiffness onto the extra coordinates (Solution::condensed_stiffness).
  bool condense = false;
  /// The iterative eigensolver on the one factor of K − σM: `block` (thick-restart block
  /// Lanczos, `block_size` right-hand sides per solve; docs/benchmarks.md measures it),
  /// `lanczos` (Spectra's single-vector Lanczos, the earlier path) or `slepc` (SLEPc's
  /// Krylov–Schur on a MUMPS Cholesky factor; it starts PETSc and MPI on first use). The factor
  /// is CHOLMOD's on one process and MUMPS's, over every rank, under mpirun (gearvib/fem/mpi.hpp).
  /// Unset: `block` on one process, `slepc` under mpirun (whose Krylov vectors are split over
  /// the ranks; the block Lanczos keeps its basis on rank 0; docs/scale.md times both).
  enum class Eigensolver { block, lanczos, slepc };
  std::optional<Eigensolver> eigensolver;
  int block_size = 8;
  /// Receives one line per stage and Lanczos progress (nothing when empty).
  std::function<void(const std::string&)> progress;
  /// Throws io::InputError naming the field (`SolveOptions::modes`, …) when one is out of range.
  void validate() const;
};

/// The names of SolveOptions::Eigensolver as the programs and the Python module spell them.
inline const std::vector<std::string>& eigensolver_names() {
  static const std::vector<std::string> names{"block", "lanczos", "slepc"};
  return names;
}
/// SolveOptions::Eigensolver by its name (eigensolver_names()); throws io::InputError naming
/// `key` and the value otherwise.
SolveOptions::Eigensolver eigensolver_from_name(const std::string& name, const std::string& key = "--eigensolver");

}  // namespace gearvib::fem
