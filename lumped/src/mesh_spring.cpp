#include "gearvib/lumped/mesh_spring.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace gearvib::lumped {

MeshAngles mesh_angles(double pressure_angle, double helix_angle, double position_angle, int gamma) {
  MeshAngles a;
  a.transverse_pressure = std::atan(std::tan(pressure_angle) / std::cos(helix_angle));
  a.oblique_helix = std::asin(std::cos(pressure_angle) * std::sin(helix_angle));
  a.orientation = gamma > 0 ? M_PI + position_angle + a.transverse_pressure
                            : position_angle - a.transverse_pressure;
  return a;
}

Eigen::Vector3d line_of_action(const MeshAngles& a, int gamma) {
  return {gamma * std::sin(a.oblique_helix), -std::sin(a.orientation) * std::cos(a.oblique_helix),
          std::cos(a.orientation) * std::cos(a.oblique_helix)};
}

Eigen::Matrix<double, 6, 1> point_projection(const Eigen::Vector3d& normal,
                                             const Eigen::Vector3d& point,
                                             const Eigen::Vector3d& centre) {
  // n · (θ × r) = θ · (r × n)
  Eigen::Matrix<double, 6, 1> row;
  row << normal, (point - centre).cross(normal);
  return row;
}

Eigen::Matrix<double, 12, 1> mesh_coupling_vector(const Eigen::Vector3d& normal,
                                                  const Eigen::Vector3d& pitch_point,
                                                  const Eigen::Vector3d& pinion_centre,
                                                  const Eigen::Vector3d& gear_centre) {
  Eigen::Matrix<double, 12, 1> w;
  w << -point_projection(normal, pitch_point, pinion_centre),
      point_projection(normal, pitch_point, gear_centre);
  return w;
}

}  // namespace gearvib::lumped
