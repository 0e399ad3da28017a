#pragma once
/// \file
/// The mesh spring of the paper's eq. (3): δ_i = n_i · (u_g(P_i) − u_p(P_i)) + e_i.

#include <Eigen/Core>

namespace gearvib::lumped {

/// Angles of eq. (1) for one mesh, radians.
struct MeshAngles {
  double transverse_pressure = 0.0;  ///< φ_t = atan(tan φ / cos ψ)
  double oblique_helix = 0.0;        ///< ψ_t = asin(cos φ sin ψ)
  double orientation = 0.0;          ///< α = π + β + φ_t (cw) or β − φ_t (ccw)
};

/// Eq. (1a–c) from the normal pressure angle φ, helix angle ψ and position angle β (radians) and
/// the rotation coefficient γ (+1 cw, −1 ccw).
MeshAngles mesh_angles(double pressure_angle, double helix_angle, double position_angle, int gamma);

/// Unit line-of-action direction n_i = (γ sin ψ_t, −sin α cos ψ_t, cos α cos ψ_t).
Eigen::Vector3d line_of_action(const MeshAngles& angles, int gamma);

/// The 12-vector w with δ_i = w · {u_p, u_g} (before e_i): rigid-body kinematics
/// u_v(P) = u_v + θ_v × (P − c_v) projected on `normal`; the pinion half carries the minus sign.
/// `pitch_point`, `pinion_centre`, `gear_centre` in m; coordinates (u_x, u_y, u_z, θ_x, θ_y, θ_z).
Eigen::Matrix<double, 12, 1> mesh_coupling_vector(const Eigen::Vector3d& normal,
                                                  const Eigen::Vector3d& pitch_point,
                                                  const Eigen::Vector3d& pinion_centre,
                                                  const Eigen::Vector3d& gear_centre);

/// The 6-vector that maps one body's coordinates to the motion of a point along `normal`:
/// n · (u + θ × (point − centre)).
Eigen::Matrix<double, 6, 1> point_projection(const Eigen::Vector3d& normal,
                                             const Eigen::Vector3d& point,
                                             const Eigen::Vector3d& centre);

}  // namespace gearvib::lumped
