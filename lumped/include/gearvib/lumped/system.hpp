#pragma once
/// \file
/// The assembled lumped model: M and K in the solved coordinates, and the map T from the
/// solved coordinates to the full ones (U = T U^R, the paper's eq. 8).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gearvib/lumped/gear_train.hpp"

namespace gearvib::lumped {

/// The motion family of a coordinate, as in the columns of the paper's Table 1.
enum class Family { axial, transverse, torsional, tilt };

/// `"axial"`, `"transverse"`, `"torsional"` or `"tilt"`.
const char* to_string(Family family);

/// One coordinate: its label (`pinion1.u_x`, `countershaft1.theta_y`, `engine.theta_x`) and family.
struct Coordinate {
  std::string label;
  Family family = Family::axial;
};

/// M U'' + K U = F in the solved coordinates: 12n+2 − 4·(rigid counter-shafts)
/// + 6·(extra Timoshenko nodes).
struct System {
  Eigen::MatrixXd stiffness;  ///< K, n_dofs × n_dofs, symmetric positive semi-definite
  Eigen::VectorXd mass;       ///< the diagonal of M (M is diagonal by construction), n_dofs
  std::vector<Coordinate> coordinates;       ///< the solved coordinates, n_dofs
  std::vector<Coordinate> full_coordinates;  ///< the full coordinates, 12n+2 + 6·(extra nodes)
  Eigen::SparseMatrix<double> expansion;     ///< T: U_full = T U, full × n_dofs
  /// Start of body b's 6 coordinates in the full vector (b as in GearTrain::bodies).
  std::vector<int> body_offset;
  std::vector<double> body_radius;  ///< pitch radius of body b, m
  /// Per mesh i (0-based): w_i of δ_i = w_i · {u_p,i, u_g,i} + e_i on the full coordinates of
  /// bodies 2i and 2i+1, and k_m,i in N/m.
  std::vector<Eigen::Matrix<double, 12, 1>> mesh_coupling;
  std::vector<double> mesh_stiffness;
  /// The stiffness-free deformation rows of every spring element (bearing components, meshes,
  /// couplings, shaft elements), unit length, on the solved coordinates: K = Σ k_e b_e b_eᵀ
  /// over them with k_e > 0, so null(K) = null(B) whatever the stiffness magnitudes.
  Eigen::SparseMatrix<double> constraint_rows;
  int engine_index = 0;  ///< engine.theta_x in the full vector
  int load_index = 0;    ///< load.theta_x in the full vector

  int n_dofs() const { return static_cast<int>(mass.size()); }
  int n_full_dofs() const { return static_cast<int>(full_coordinates.size()); }
};

/// Assembles M and K of the gear train: bodies, bearings, meshes (k_m w wᵀ), engine and load,
/// Timoshenko counter-shafts (lumped half masses per element) and quasi-rigid counter-shafts
/// (axial and torsional springs, then T). Cost O(n_dofs²) for the dense K.
System assemble(const GearTrain& train);

/// The train's springs without its counter-shafts, on the full coordinates (12n+2, T = I):
/// bearings, meshes (k_m w wᵀ), engine and load with their couplings; masses of the bodies and
/// rotors only. This is what the FE model attaches to its reference nodes, where the shafts
/// and gear bodies are elastic solids instead. Without the meshes when `with_meshes` is false.
System assemble_springs(const GearTrain& train, bool with_meshes = true);
/// K without the mesh springs: the part of K that position angles, pressure and helix angles
/// and mesh stiffnesses leave unchanged. Same layout as assemble(train).
Eigen::MatrixXd stiffness_without_meshes(const GearTrain& train);

/// Replaces the mesh springs of `system` by those of `train` (same bodies, shafts and layout;
/// only mesh angles or stiffnesses differ): K = `base` + Σ k_m,i (Tᵀw_i)(Tᵀw_i)ᵀ. The constraint
/// rows are dropped, so solve_modes() falls back to counting rigid modes by eigenvalue. With
/// `leave_out` ≥ 0 that mesh's spring is left out of K (its coupling and stiffness are set).
void set_meshes(System& system, const Eigen::MatrixXd& base, const GearTrain& train, int leave_out = -1);
/// Only the mesh springs' couplings and stiffnesses of `train`, K as it was (constraint rows
/// dropped as by set_meshes()).
void set_mesh_springs(System& system, const GearTrain& train);

/// w_i of mesh i (0-based) on the full coordinates: zero outside pinion i and gear i.
Eigen::VectorXd full_mesh_vector(const System& system, int mesh);

/// δ_i = w_i · {u_p,i, u_g,i} of every mesh for full-coordinate vectors (columns of `full`):
/// n_meshes × full.cols().
Eigen::MatrixXd mesh_deflections(const System& system, const Eigen::MatrixXd& full);

/// Full-coordinate shapes T Φ of solved-coordinate shapes Φ (n_dofs × k).
Eigen::MatrixXd expand(const System& system, const Eigen::MatrixXd& shapes);

/// A symmetric stiffness k condensed statically onto the coordinates `keep` (in that order):
/// K_kk − K_ki K_ii⁻¹ K_ik over the other coordinates that k couples (a non-zero diagonal);
/// those must make K_ii positive definite.
Eigen::MatrixXd condense(const Eigen::MatrixXd& k, const std::vector<int>& keep);

}  // namespace gearvib::lumped
