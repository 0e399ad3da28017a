#include "stability_cases.hpp"

#include <mpreal.h>
#include <unsupported/Eigen/MPRealSupport>
#include <Eigen/Eigenvalues>

#include "gearvib/core/format.hpp"
#include "test_scenes.hpp"

namespace gearvib::test {

using lumped::Scene;

std::vector<StabilityCase> stability_cases() {
  std::vector<StabilityCase> cases;
  auto add = [&](std::string name, Scene s, int rigid, bool reference = true) {
    cases.push_back({std::move(name), std::move(s), rigid, reference});
  };
  const Scene spur = generic_scene(2);
  const Scene helical = generic_scene(2, {lumped::ShaftModel::timoshenko, 20.0});
  for (double k : {1e5, 1e7, 1e10, 1e13}) {
    Scene s = helical;
    for (auto& m : s.meshes) m.stiffness = k;
    add("mesh stiffness " + io::format_number(k) + " N/m", s, 5);
  }
  for (double kb : {0.0, 1e3, 1e13}) {
    Scene s = spur;
    for (auto& m : s.meshes)
      m.pinion.bearing = m.gear.bearing = {kb, kb, kb, {0.0, 0.0}};
    add("bearings " + io::format_number(kb) + " N/m (spur)", s, kb == 0.0 ? -1 : 5);
  }
  {
    Scene s = helical;
    s.meshes[0].gear = point_body(0.0675, 1e4, 1e3, 1e3, 5e8);  // 1e4 x mass, ~1e8 x inertia
    s.meshes[1].pinion = point_body(0.045, 1e-2, 1e-5, 1e-5, 5e8);
    add("inertia ratio 1e8 between bodies", s, 5);
  }
  for (double inertia : {1e-6, 1e6}) {
    Scene s = helical;
    s.engine.inertia = s.load.inertia = inertia;
    add("engine and load inertia " + io::format_number(inertia) + " kg m^2", s, 5);
  }
  for (double helix : {0.0, 45.0})
    for (double pressure : {10.0, 35.0}) {
      Scene s = generic_scene(3, {lumped::ShaftModel::rigid, helix, 75.0});
      for (auto& m : s.meshes) m.pressure_angle = pressure;
      add("helix " + io::format_number(helix) + " deg, pressure " + io::format_number(pressure) +
              " deg, beta step 75 deg",
          s, 5);
    }
  for (double beta : {90.0, 180.0, 270.0, 359.0}) {
    Scene s = generic_scene(3, {lumped::ShaftModel::timoshenko, 20.0, beta});
    add("beta step " + io::format_number(beta) + " deg", s, 5);
  }
  {
    Scene s = helical;
    s.countershafts[0].length = 0.005;
    s.countershafts[0].diameter = 0.04;
    s.meshes[0].gear.bore_radius = s.meshes[1].pinion.bore_radius = 0.01;
    add("stubby counter-shaft 5 mm x 40 mm (Phi >> 1)", s, 5);
  }
  {
    Scene s = helical;
    s.countershafts[0].length = 5.0;
    s.countershafts[0].diameter = 0.05;
    s.countershafts[0].elements = 8;
    add("slender counter-shaft 5 m x 50 mm, 8 elements", s, 5);
  }
  {
    Scene s = helical;
    s.countershafts[0].diameter = 0.005;
    s.countershafts[0].length = 0.5;
    add("thin counter-shaft 5 mm x 0.5 m", s, 5);
  }
  {
    // Unity-ratio spur pair, equal bodies, isotropic bearings: exactly repeated y/z pairs.
    Scene s = generic_scene(1);
    s.meshes[0].gear = s.meshes[0].pinion;
    s.meshes[0].pinion.bearing = s.meshes[0].gear.bearing = {5e8, 5e8, 5e8, {1e5, 1e5}};
    add("repeated frequencies (symmetric spur pair)", s, 1);
  }
  for (double ratio : {1e-9, 1e-12}) {
    // A near-mechanism: the load coupling `ratio` times the mesh's torsional stiffness.
    Scene s = helical;
    const double rb = 0.0675 * std::cos(20.0 * M_PI / 180.0);
    s.load.torsional_stiffness = ratio * 4e8 * rb * rb;
    add("near-mechanism: load coupling " + io::format_number(ratio) + " of the mesh", s, 5);
  }
  {
    Scene s = generic_scene(50, {lumped::ShaftModel::timoshenko, 20.0});
    add("n = 50, Timoshenko shafts", s, 5, /*reference=*/false);
    s = generic_scene(50, {lumped::ShaftModel::rigid, 20.0});
    add("n = 50, rigid shafts", s, 5, /*reference=*/false);
  }
  return cases;
}

Eigen::VectorXd reference_eigenvalues(const lumped::System& system) {
  using mpfr::mpreal;
  mpreal::set_default_prec(256);
  using MatrixXmp = Eigen::Matrix<mpreal, Eigen::Dynamic, Eigen::Dynamic>;
  const int n = system.n_dofs();
  MatrixXmp A(n, n);
  std::vector<mpreal> scale(n);
  for (int i = 0; i < n; ++i) scale[i] = 1 / mpfr::sqrt(mpreal(system.mass(i)));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = scale[i] * mpreal(system.stiffness(i, j)) * scale[j];
  Eigen::SelfAdjointEigenSolver<MatrixXmp> solver(A, Eigen::EigenvaluesOnly);
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda(i) = solver.eigenvalues()(i).toDouble();
  return lambda;
}

}  // namespace gearvib::test
