#pragma once
/// \file
/// Natural frequencies and mass-normalised mode shapes of the lumped model.

#include <string>

#include <Eigen/Core>

#include "gearvib/core/status.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::lumped {

/// Options of solve_modes().
struct ModalOptions {
  /// Take the number of rigid-body modes from the structure of K (structural_rigid_modes(),
  /// independent of stiffness magnitudes); false counts the eigenvalues below the resolution.
  bool check_null_space = true;
  /// Re-solve in long double (64-bit mantissa) when double keeps fewer than
  /// `fallback_digits` digits on some flexible mode or cannot separate it from zero.
  bool extended_precision = true;
  double fallback_digits = 8.0;
  /// Below this many significant digits on any flexible frequency the result is `inaccurate`.
  double min_digits = 6.0;
  /// Above this max relative residual or M-orthogonality error the result is `inaccurate`.
  double accuracy_tolerance = 1e-9;
  /// Compute max_residual and orthogonality_error (two O(n³) products); sweeps may skip them.
  bool diagnostics = true;
  /// Throws io::InputError naming the field (`ModalOptions::accuracy_tolerance`, …) when a
  /// digit count lies outside [0, 20] or the tolerance is not > 0.
  void validate() const;
};

/// All modes of M Φ'' + K Φ = 0, ascending.
struct ModalResult {
  Eigen::VectorXd eigenvalues;     ///< ω², rad²/s², as computed (rigid ones near 0), n_dofs
  Eigen::VectorXd frequencies_hz;  ///< ω/2π, Hz, ascending; exactly 0 for rigid-body modes
  Eigen::MatrixXd shapes;          ///< n_dofs × n_dofs, column r mass-normalised: ΦᵀMΦ = I
  int n_rigid = 0;                 ///< rigid-body modes: the first n_rigid columns
  /// Estimated significant digits of each frequency: −log10(n ε ω²_max / (2 ω_r²)), the
  /// dense solver's absolute eigenvalue error n ε ω²_max relative to the mode (0 for rigid).
  Eigen::VectorXd digits;
  double min_digits = 0.0;    ///< the least over flexible modes (16 when there are none)
  double condition = 1.0;     ///< ω²_max / ω²_min over flexible modes
  std::string precision = "double";  ///< arithmetic of the solve: "double" or "long double"
  double max_residual = 0.0;  ///< max_r ‖Kφ_r − ω_r²Mφ_r‖ / (‖K‖_F ‖φ_r‖)
  double orthogonality_error = 0.0;  ///< max |ΦᵀMΦ − I|
  Status status = Status::success;
  std::string message;  ///< why the status is not success, else ""

  int n_modes() const { return static_cast<int>(frequencies_hz.size()); }
  bool is_rigid(int mode) const { return mode < n_rigid; }
};

/// The number of rigid-body modes, dim null(K), from the rank of the system's stiffness-free
/// constraint rows (rotations scaled by the mean pitch radius to lengths), by column-pivoted
/// QR with threshold 1e-10: independent of how stiff each spring is, so a 1e13 N/m mesh beside
/// a 1e2 N m/rad coupling does not blur it. −1 when the system carries no constraint rows
/// (after set_meshes()); solve_modes() then counts eigenvalues below its resolution.
int structural_rigid_modes(const System& system);

/// Solves the dense symmetric eigenproblem (K − ω²M)φ = 0 for all modes. M is diagonal, so it
/// solves M^{-1/2} K M^{-1/2} v = ω² v (Eigen's SelfAdjointEigenSolver, tridiagonal QR) and
/// φ = M^{-1/2} v: the symmetric scaling also equilibrates translations against rotations.
/// The first structural_rigid_modes() modes are the rigid-body ones. When double precision
/// cannot resolve a flexible mode (see ModalOptions) it solves again in long double.
/// Never throws for numerical trouble: a failed or inaccurate solve says so in status/message;
/// invalid options throw io::InputError (ModalOptions::validate()).
ModalResult solve_modes(const System& system, const ModalOptions& options = {});

}  // namespace gearvib::lumped
