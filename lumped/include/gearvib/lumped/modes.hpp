#pragma once
/// \file
/// Natural frequencies and mass-normalised mode shapes of the lumped model.

#include <string>

#include <Eigen/Core>

#include "gearvib/lumped/system.hpp"

namespace gearvib::lumped {

/// Options of solve_modes().
struct ModalOptions {
  /// A mode is a rigid-body mode when ω² ≤ rigid_tolerance · ω²_max. Relative to the spectrum,
  /// never an absolute frequency: a dense symmetric eigensolver resolves ω² only to about
  /// ε · ω²_max (ε = 2.2e-16), so below this bound a computed ω² is indistinguishable from 0.
  double rigid_tolerance = 1e-11;
  /// Above this max relative residual or M-orthogonality error the result is `inaccurate`.
  double accuracy_tolerance = 1e-9;
};

/// How a modal solve ended.
enum class ModalStatus { success, inaccurate, failed };

/// `"success"`, `"inaccurate"` or `"failed"`.
const char* to_string(ModalStatus status);

/// All modes of M Φ'' + K Φ = 0, ascending.
struct ModalResult {
  Eigen::VectorXd eigenvalues;     ///< ω², rad²/s², as computed (rigid ones near 0), n_dofs
  Eigen::VectorXd frequencies_hz;  ///< ω/2π, Hz, ascending; exactly 0 for rigid-body modes
  Eigen::MatrixXd shapes;          ///< n_dofs × n_dofs, column r mass-normalised: ΦᵀMΦ = I
  int n_rigid = 0;                 ///< rigid-body modes: the first n_rigid columns
  double max_residual = 0.0;  ///< max_r ‖Kφ_r − ω_r²Mφ_r‖ / (‖K‖_F ‖φ_r‖)
  double orthogonality_error = 0.0;  ///< max |ΦᵀMΦ − I|
  ModalStatus status = ModalStatus::success;
  std::string message;  ///< why the status is not success, else ""

  int n_modes() const { return static_cast<int>(frequencies_hz.size()); }
  bool is_rigid(int mode) const { return mode < n_rigid; }
};

/// Solves the dense symmetric eigenproblem (K − ω²M)φ = 0 for all modes. M is diagonal, so it
/// solves M^{-1/2} K M^{-1/2} v = ω² v (Eigen's SelfAdjointEigenSolver, tridiagonal QR) and
/// φ = M^{-1/2} v: the symmetric scaling also equilibrates translations against rotations.
/// Never throws for numerical trouble: a failed or inaccurate solve says so in status/message.
ModalResult solve_modes(const System& system, const ModalOptions& options = {});

}  // namespace gearvib::lumped
