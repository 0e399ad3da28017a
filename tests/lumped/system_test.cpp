// The assembled system's invariants (symmetry, dimensions, T, the mesh springs) and the scene
// keys that sweeps address by path.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace gearvib::lumped {
namespace {

TEST(System, DimensionsSymmetryAndTheMeshSpringsAreWhatTheModelSays) {
  for (const ShaftModel model : {ShaftModel::timoshenko, ShaftModel::rigid}) {
    test::SceneOptions so;
    so.shaft_model = model;
    so.helix_angle = 15.0;
    const int n = 3;
    const GearTrain train = make_gear_train(test::generic_scene(n, so));
    const System s = assemble(train);
    const int rigid_shafts = model == ShaftModel::rigid ? n - 1 : 0;
    EXPECT_EQ(s.n_full_dofs(), 12 * n + 2);
    EXPECT_EQ(s.n_dofs(), 12 * n + 2 - 4 * rigid_shafts);
    EXPECT_EQ(static_cast<int>(s.coordinates.size()), s.n_dofs());
    EXPECT_EQ(s.expansion.rows(), s.n_full_dofs());
    EXPECT_EQ(s.expansion.cols(), s.n_dofs());
    EXPECT_LT((s.stiffness - s.stiffness.transpose()).cwiseAbs().maxCoeff(), 1e-12 * s.stiffness.cwiseAbs().maxCoeff());
    EXPECT_GT(s.mass.minCoeff(), 0.0);
    // The springs alone (T = I) hold every mesh as k_m w wᵀ: δ_i of w_i / |w_i|² is 1.
    const System springs = assemble_springs(train);
    ASSERT_EQ(springs.n_full_dofs(), s.n_full_dofs());
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd w = full_mesh_vector(s, i);
      const Eigen::MatrixXd delta = mesh_deflections(s, w / w.squaredNorm());
      EXPECT_NEAR(delta(i, 0), 1.0, 1e-12);
      for (int j = 0; j < n; ++j) {
        if (j != i) {
          EXPECT_NEAR(delta(j, 0), 0.0, 1e-12);
        }
      }
      EXPECT_EQ(s.mesh_stiffness[static_cast<std::size_t>(i)], 4e8);
    }
    // Without meshes, then with them again: K is rebuilt exactly.
    System rebuilt = s;
    set_meshes(rebuilt, stiffness_without_meshes(train), train);
    EXPECT_LT((rebuilt.stiffness - s.stiffness).cwiseAbs().maxCoeff(), 1e-9 * s.stiffness.cwiseAbs().maxCoeff());
  }
}

TEST(System, ACalibratedShaftKeepsItsStationsAndCondensesToTheCalibrationsStructure) {
  // A calibration whose structure is the 1-element model's springs and shafts scaled by 1.5 (any
  // symmetric PSD matrix on the 12n + 2 coordinates would do), on a scene of 6-element shafts.
  test::SceneOptions so;
  so.elements = 6;
  Scene scene = test::generic_scene(2, so);
  Scene one = scene;
  for (auto& c : one.countershafts) c.elements = 1;
  const Eigen::MatrixXd structure = 1.5 * stiffness_without_meshes(make_gear_train(one));
  auto calibration = std::make_shared<Calibration>();
  for (const auto& c : assemble(make_gear_train(one)).full_coordinates) calibration->coordinates.push_back(c.label);
  calibration->structure = structure;
  for (const auto& b : make_gear_train(one).bodies) calibration->bodies.push_back({b.name, 0.0, {}, {}});
  for (auto& b : calibration->bodies) b.transfer.setIdentity(), b.compliance.setZero();
  scene.calibration = calibration;
  const GearTrain train = make_gear_train(scene);
  const System s = assemble(train);
  const System paper = assemble(make_gear_train([&] { Scene p = scene; p.calibration.reset(); return p; }()));
  // The same coordinates and masses as the paper's model, the stations included.
  ASSERT_EQ(s.n_full_dofs(), 12 * 2 + 2 + 6 * 5);
  ASSERT_EQ(s.n_dofs(), paper.n_dofs());
  EXPECT_EQ((s.mass - paper.mass).cwiseAbs().maxCoeff(), 0.0);
  // Condensed onto the 12n + 2 coordinates (the stations eliminated), K without the meshes is
  // the calibration's structure.
  const Eigen::MatrixXd k = stiffness_without_meshes(train);
  std::vector<int> outer, inner;
  for (int r = 0; r < s.n_full_dofs(); ++r)
    (s.full_coordinates[static_cast<std::size_t>(r)].label.find(".node") == std::string::npos ? outer : inner).push_back(r);
  const auto block = [&](const std::vector<int>& a, const std::vector<int>& b) {
    Eigen::MatrixXd m(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = k(a[i], b[j]);
    return m;
  };
  const Eigen::MatrixXd k_oi = block(outer, inner);
  const Eigen::MatrixXd condensed = block(outer, outer) - k_oi * block(inner, inner).ldlt().solve(k_oi.transpose());
  EXPECT_LT((condensed - structure).norm(), 1e-9 * structure.norm());
  // The inner stations keep the lumped shaft between them: K there is the paper model's.
  const Eigen::MatrixXd k_paper = stiffness_without_meshes(make_gear_train([&] { Scene p = scene; p.calibration.reset(); return p; }()));
  double inner_difference = 0.0;
  for (int a : inner)
    for (int b : inner) inner_difference = std::max(inner_difference, std::abs(k(a, b) - k_paper(a, b)));
  EXPECT_LT(inner_difference, 1e-12 * k_paper.cwiseAbs().maxCoeff());
}

TEST(ScenePath, SetsTheKeyItNamesAndSaysWhatTheChangeTouches) {
  Scene scene = test::generic_scene(2);
  const SceneKey beta = scene_key(scene, "mesh[2].position_angle");
  EXPECT_EQ(beta.kind, ChangeKind::meshes);
  beta.set(scene, 75.0);
  EXPECT_EQ(scene.meshes[1].position_angle, 75.0);
  const SceneKey phase = scene_key(scene, "damping.modal_ratio");
  EXPECT_EQ(phase.kind, ChangeKind::forcing);
  phase.set(scene, 0.03);
  EXPECT_EQ(scene.modal_ratio.value_or(0.0), 0.03);
  const SceneKey radius = scene_key(scene, "mesh[1].gear.pitch_radius");
  EXPECT_EQ(radius.kind, ChangeKind::model);
  radius.set(scene, 0.08);
  EXPECT_EQ(scene.meshes[0].gear.pitch_radius, 0.08);
  EXPECT_THROW(scene_key(scene, "mesh[3].position_angle"), std::invalid_argument);  // n = 2
  EXPECT_THROW(scene_key(scene, "mesh[1].position_angel"), std::invalid_argument);
}

}  // namespace
}  // namespace gearvib::lumped
