#include "gearvib/lumped/timoshenko.hpp"

#include <cmath>

namespace gearvib::lumped {

double cowper_shear_coefficient(double nu, double m) {
  const double s = (1.0 + m * m) * (1.0 + m * m);
  return 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m * m);
}

BeamSection circular_section(double youngs_modulus, double poisson_ratio, double r_o, double r_i) {
  BeamSection s;
  s.youngs_modulus = youngs_modulus;
  s.shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
  s.area = M_PI * (r_o * r_o - r_i * r_i);
  s.second_moment = M_PI * (std::pow(r_o, 4) - std::pow(r_i, 4)) / 4.0;
  s.polar_moment = 2.0 * s.second_moment;
  s.shear_coefficient = cowper_shear_coefficient(poisson_ratio, r_i / r_o);
  return s;
}

double shear_parameter(const BeamSection& s, double length) {
  return 12.0 * s.youngs_modulus * s.second_moment /
         (s.shear_coefficient * s.shear_modulus * s.area * length * length);
}

Eigen::Matrix<double, 12, 12> timoshenko_stiffness(const BeamSection& s, double L) {
  Eigen::Matrix<double, 12, 12> k = Eigen::Matrix<double, 12, 12>::Zero();
  const double axial = s.axial_rigidity() / L;
  const double torsion = s.torsional_rigidity() / L;
  const double phi = shear_parameter(s, L);
  const double c = s.bending_factor * s.youngs_modulus * s.second_moment / ((1.0 + phi) * L * L * L);

  auto pair = [&k](int a, int b, double value) {
    k(a, b) += value;
    if (a != b) k(b, a) += value;
  };
  pair(0, 0, axial), pair(6, 6, axial), pair(0, 6, -axial);
  pair(3, 3, torsion), pair(9, 9, torsion), pair(3, 9, -torsion);
  // Bending in the x-y plane: (u_y, θ_z) at nodes 1 and 2, θ_z = ∂u_y/∂x.
  // Bending in the x-z plane: (u_z, θ_y), θ_y = −∂u_z/∂x flips the sign of every u–θ term.
  for (const auto& [u1, t1, u2, t2, sign] :
       {std::tuple{1, 5, 7, 11, 1.0}, std::tuple{2, 4, 8, 10, -1.0}}) {
    pair(u1, u1, 12.0 * c);
    pair(u1, t1, sign * 6.0 * L * c);
    pair(u1, u2, -12.0 * c);
    pair(u1, t2, sign * 6.0 * L * c);
    pair(t1, t1, (4.0 + phi) * L * L * c);
    pair(t1, u2, -sign * 6.0 * L * c);
    pair(t1, t2, (2.0 - phi) * L * L * c);
    pair(u2, u2, 12.0 * c);
    pair(u2, t2, -sign * 6.0 * L * c);
    pair(t2, t2, (4.0 + phi) * L * L * c);
  }
  return k;
}

}  // namespace gearvib::lumped
