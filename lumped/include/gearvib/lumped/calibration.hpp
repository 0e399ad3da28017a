#pragma once
/// \file
/// An FE-calibrated stiffness for the lumped model: what the elastic solids of the FE model
/// (counter-shafts, gear discs) put between the lumped coordinates, found by static condensation
/// (studies::calibrate()), in a file that `gearvib modes`, `response` and `sweep` read through
/// the scene key `[calibration] stiffness_file`.
///
/// The lumped model of a calibrated scene keeps its coordinates and masses (a Timoshenko
/// counter-shaft its inner stations; a quasi-rigid one becomes one elastic element with its mass
/// half at each end), its mesh stiffnesses k_m, engine and load inertias and the layout; the
/// file replaces
/// - every stiffness but the meshes' (shafts, gear discs, bearings, engine and load springs) by
///   `structure`, on the train's coordinates without inner stations (12n + 2, engine first, load
///   last), each body's coordinates its mass-weighted rigid-body motion in the FE. Inner stations
///   keep their shaft elements, and the structure's difference from what those condense to is
///   added on the 12n + 2 coordinates, so that condensed onto them the stiffness is `structure`;
/// - each mesh's rigid contact with its bodies by the FE's path from those coordinates to the
///   teeth: per body, `mesh_transfer` T (the teeth node's motion per unit body motion, the other
///   bodies held) and `mesh_compliance` C (6 × 6, the teeth node's compliance, the bodies held);
///   the mesh spring becomes k_eff (v_p·u_p + v_g·u_g)² with v = Tᵀw and
///   k_eff = 1 / (1/k_m + w_pᵀC_p w_p + w_gᵀC_g w_g).
/// When a sweep or map moves a pitch point, each body's T and C are turned about its axis by the
/// angle the pitch point moved from `patch_angle` (exact for axisymmetric discs and bearings).
///
/// Format (TOML; every number written with 17 significant digits, so that a file read back gives
/// the same model to the last bit):
///
///     format = "gearvib calibrated stiffness 2"
///     origin = "…"                          # what produced it (free text)
///     coordinates = ["engine.theta_x", "pinion1.u_x", …]   # N labels
///     structure = [[…], …]                  # N x N, symmetric; N/m, N, N m/rad
///     [[body]]                              # one per gear body, in the order of the coordinates
///     name = "pinion1"
///     patch_angle = 0.0                     # rad, the pitch point's angle about the body axis
///     mesh_transfer = [[…], …]              # 6 x 6
///     mesh_compliance = [[…], …]            # 6 x 6, symmetric
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace gearvib::lumped {

/// One gear body's path from its coordinates to the node its mesh acts on.
struct CalibratedBody {
  std::string name;
  double patch_angle = 0.0;  ///< rad, the pitch point's angle about the body's axis, atan2(z, y)
  Eigen::Matrix<double, 6, 6> transfer = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 6> compliance = Eigen::Matrix<double, 6, 6>::Zero();
};

struct Calibration {
  std::string source;                    ///< the file, for messages
  std::string origin;                    ///< what produced it
  std::vector<std::string> coordinates;  ///< labels of the N full coordinates
  Eigen::MatrixXd structure;             ///< N × N, symmetric positive semi-definite
  std::vector<CalibratedBody> bodies;    ///< 2n, in the train's order
};

/// The format line of the file.
inline constexpr const char* kCalibrationFormat = "gearvib calibrated stiffness 2";

/// Mesh `mesh` of a calibrated train: its effective vector v on the two bodies' coordinates and
/// k_eff, for the line of action w (on the two bodies, pinion first), the pitch point P, the body
/// centres and k_m (the rotation by the pitch point's move included).
std::pair<Eigen::Matrix<double, 12, 1>, double> calibrated_mesh(const Calibration& c, int mesh,
                                                                const Eigen::Matrix<double, 12, 1>& w,
                                                                const Eigen::Vector3d& pitch_point,
                                                                const Eigen::Vector3d& pinion_centre,
                                                                const Eigen::Vector3d& gear_centre, double k_m);

/// Reads and checks a calibration file (format line, sizes, finite numbers, symmetry to 1e-9 of
/// the largest entry); throws io::InputError naming `path` and the key.
Calibration read_calibration(const std::string& path);

/// The file's text (the format above).
std::string calibration_text(const Calibration& calibration);

}  // namespace gearvib::lumped
