// The assembled system's invariants (symmetry, dimensions, T, the mesh springs) and the scene
// keys that sweeps address by path.
#include <cmath>

#include <gtest/gtest.h>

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
