#pragma once
// Extreme scenes generated in code for the numerical-stability suite, and a 256-bit reference
// eigen-solve of the same K and M (MPFR through mpreal and Eigen's MPRealSupport).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::test {

/// One extreme scene.
struct StabilityCase {
  std::string name;
  lumped::Scene scene;
  int expected_rigid = -1;  ///< rigid-body modes known by hand, or −1 when only the reference tells
  bool reference = true;    ///< run the 256-bit reference (small models only)
};

/// Every case of the suite: stiffness, bearing, inertia and size extremes, angles, shafts from
/// stubby to slender, n = 50, repeated frequencies and near-mechanisms.
std::vector<StabilityCase> stability_cases();

/// ω² of (K − ω²M)φ = 0 for the system's double K and M, solved in 256-bit arithmetic.
Eigen::VectorXd reference_eigenvalues(const lumped::System& system);

}  // namespace gearvib::test
