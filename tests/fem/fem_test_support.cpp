#include "fem_test_support.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "gearvib/lumped/timoshenko.hpp"

namespace gearvib::test {

Eigen::VectorXd timoshenko_bending_hz(double length, double radius, const lumped::Material& m,
                                      bool clamped, int elements) {
  const auto section = lumped::circular_section(m.youngs_modulus, m.poisson_ratio, radius, 0.0);
  const double le = length / elements;
  const auto k12 = lumped::timoshenko_stiffness(section, le);
  const int idx[4] = {1, 5, 7, 11};  // u_y, θ_z of both nodes: bending in the x-y plane
  const int n = 2 * (elements + 1);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(n);
  const double half = 0.5 * m.density * section.area * le;
  const double rotary = 0.5 * m.density * section.second_moment * le;
  for (int e = 0; e < elements; ++e) {
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) k(2 * e + a, 2 * e + b) += k12(idx[a], idx[b]);
    mass(2 * e) += half, mass(2 * e + 2) += half;
    mass(2 * e + 1) += rotary, mass(2 * e + 3) += rotary;
  }
  const int first = clamped ? 2 : 0;
  const int size = n - first;
  const Eigen::VectorXd s = mass.tail(size).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd a = s.asDiagonal() * k.bottomRightCorner(size, size) * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a, Eigen::EigenvaluesOnly);
  std::vector<double> hz;
  for (int i = clamped ? 0 : 2; i < size; ++i)  // a free beam's first two are rigid
    hz.push_back(std::sqrt(eig.eigenvalues()(i)) / (2.0 * M_PI));
  return Eigen::Map<Eigen::VectorXd>(hz.data(), static_cast<Eigen::Index>(hz.size()));
}

}  // namespace gearvib::test
