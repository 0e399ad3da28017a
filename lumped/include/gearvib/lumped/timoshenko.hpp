#pragma once
/// \file
/// Przemieniecki's two-node Timoshenko beam element along +X (Theory of Matrix Structural
/// Analysis, 1968), with Cowper's (1966) shear coefficient for circular sections.

#include <Eigen/Core>

namespace gearvib::lumped {

/// Cowper's shear coefficient κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²) of a solid
/// (m = 0) or hollow circular section, m = inner/outer radius in [0, 1).
double cowper_shear_coefficient(double poisson_ratio, double radius_ratio);

/// Section and material of a uniform circular shaft.
struct BeamSection {
  double youngs_modulus = 0.0;  ///< E, Pa
  double shear_modulus = 0.0;   ///< G, Pa
  double area = 0.0;            ///< A, m²
  double second_moment = 0.0;   ///< I = I_y = I_z, m⁴
  double polar_moment = 0.0;    ///< J, m⁴
  double shear_coefficient = 0.0;  ///< κ
  /// Effective-stiffness factors of the lumped model (scene table `[effective]`, docs/update.md):
  /// on EA, on GJ, and on the bending block (EI and κGA together, so Φ is kept and the element's
  /// bending stiffness is linear in the factor). 1 = the section as built.
  double axial_factor = 1.0, torsion_factor = 1.0, bending_factor = 1.0;
  double axial_rigidity() const { return axial_factor * youngs_modulus * area; }       ///< EA, N
  double torsional_rigidity() const { return torsion_factor * shear_modulus * polar_moment; }  ///< GJ, N m²
};

/// The section of a circular shaft of outer radius `r_o` and inner radius `r_i` (m).
BeamSection circular_section(double youngs_modulus, double poisson_ratio, double r_o, double r_i);

/// Shear parameter Φ = 12EI/(κGAL²) of an element of length `length` (m).
double shear_parameter(const BeamSection& section, double length);

/// 12 × 12 stiffness of one element of length `length` (m) along +X, node coordinates
/// (u_x, u_y, u_z, θ_x, θ_y, θ_z) with θ_z = ∂u_y/∂x and θ_y = −∂u_z/∂x.
Eigen::Matrix<double, 12, 12> timoshenko_stiffness(const BeamSection& section, double length);

}  // namespace gearvib::lumped
