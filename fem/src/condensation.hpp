#pragma once
// Static condensation of the FE structure onto the lumped model's coordinates (private header),
// on the factor of A = K − σM that the modal solve already has: one bordered solve (A's
// interior with some rows held, by the factor and a small Schur complement) and one iterative
// refinement that takes the mass out (contraction |σ| / (λ_interior + |σ|) per round). Both the
// condensed stiffness between the reference nodes and the calibrated model on the bodies'
// fitted motions use them.
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

struct SolvedCoordinates;
class DofMap;
class Pencil;
class ShiftedFactor;

/// Solves with the interior of A: the solved coordinates less the `border` rows, which are held
/// at zero. A_ii⁻¹ b = z − X_b F⁻¹ z_b for z = A⁻¹ b, X_b = A⁻¹ E_b, F = (X_b)_bb.
class BorderedSolve {
 public:
  BorderedSolve(const ShiftedFactor& factor, int n, std::vector<int> border);
  /// A_ii⁻¹ b (b's border rows are ignored as zero), with zero border rows.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;
  /// Sets the border rows of v to zero.
  void zero_border(Eigen::MatrixXd& v) const;
  /// A⁻¹ E_b, for the condensation's own use of its border rows.
  const Eigen::MatrixXd& border_solutions() const { return x_; }

 private:
  const ShiftedFactor& factor_;
  std::vector<int> border_;
  Eigen::MatrixXd x_;
  Eigen::LDLT<Eigen::MatrixXd> f_;
};

/// How refine() stops: when the residual relative to the right-hand side falls to `tolerance`
/// (over the whole block, or its worst column when `per_column`), after `max_rounds`, or, with
/// `until_stalled`, when a round no longer halves it (the round-off floor).
struct Refinement {
  double tolerance = 1e-12;
  int max_rounds = 20;
  bool per_column = false;
  bool until_stalled = false;
};
struct Refined {
  int rounds = 0;
  double residual = 0.0;  ///< the smallest relative residual reached
};
/// Iterative refinement of `y` toward apply(y) = rhs with the approximate inverse `precondition`.
Refined refine(const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& apply,
               const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& precondition, const Eigen::MatrixXd& rhs,
               Eigen::MatrixXd& y, const Refinement& rule);

/// The elastic solids' stiffness condensed onto the extra coordinates, minus their springs, into
/// s.condensed_stiffness (nothing when an extra coordinate is constrained). Returns the
/// refinement rounds.
int condense(const Problem& problem, const SolvedCoordinates& dofs, const Pencil& pencil, const ShiftedFactor& factor, Solution& s);

/// The FE stiffness on the lumped coordinates (each body's fitted rigid motion) and the engine
/// and load coordinates, without the mesh springs, with each mesh side's transfer and compliance
/// (s.calibrated_structure, s.teeth_transfer, s.teeth_compliance and their exactness measures).
/// Returns the right-hand sides and rounds for the progress line; nothing without bodies or
/// meshes, or with a constrained extra coordinate.
struct CalibrationCost {
  int right_hand_sides = 0, rounds = 0;
};
CalibrationCost calibrate(const Problem& problem, const SolvedCoordinates& dofs, const DofMap* whole, const Pencil& pencil,
                          const ShiftedFactor& factor, Solution& s);

}  // namespace gearvib::fem
