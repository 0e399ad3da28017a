// Table 1 classification of modes.
#include <gtest/gtest.h>

#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "test_scenes.hpp"

namespace gearvib::lumped {
namespace {

TEST(Classify, FormatsLocationsAsTheTable) {
  EXPECT_EQ(format_locations({{1, false}, {2, true}, {3, false}}), "1, (2), 3");
  EXPECT_EQ(format_locations({}), "");
}

TEST(Classify, PureTorsionalMeshModeOfAStiffPair) {
  // One spur pair on stiff bearings: its mesh mode is θ_x only, with all its strain in the mesh.
  Scene s = test::generic_scene(1);
  s.meshes[0].pinion = test::point_body(0.045, 1.0, 2e-3, 1e-3, 1e14);
  s.meshes[0].gear = test::point_body(0.0675, 2.0, 5e-3, 2e-3, 1e14);
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  const auto classes = classify_modes(system, modes);
  // The mode holding the most mesh strain energy.
  int best = 0;
  for (int r = 0; r < modes.n_modes(); ++r)
    if (classes[r].mesh_energy_share[0] > classes[best].mesh_energy_share[0]) best = r;
  const ModeClass& c = classes[best];
  EXPECT_FALSE(c.rigid);
  EXPECT_EQ(c.dominant, lumped::Family::torsional);
  EXPECT_STREQ(c.dominant_name(), "torsional");
  EXPECT_GT(c.energy_share[static_cast<int>(Family::torsional)], 0.999);
  EXPECT_GT(c.mesh_energy_share[0], 0.99);
  ASSERT_EQ(c.locations[2].size(), 1u);
  EXPECT_EQ(c.locations[2][0].location, 1);
  // In the mesh mode pinion and gear turn the same way (r_p θ_p and r_g θ_g of like sign
  // compress the mesh): entries of like sign, so not out of phase.
  EXPECT_FALSE(c.locations[2][0].out_of_phase);
  EXPECT_TRUE(c.locations[0].empty());
  EXPECT_TRUE(c.locations[1].empty());
  // Rigid-body modes are labelled as such, and energy shares always sum to one.
  for (int r = 0; r < modes.n_modes(); ++r) {
    EXPECT_EQ(classes[r].rigid, modes.is_rigid(r));
    double sum = 0.0;
    for (double share : classes[r].energy_share) sum += share;
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

TEST(Classify, MeshStrainEnergySharesAddUpWithBearingsAndShafts) {
  // Σ_i k_i δ_i² + bearing, shaft and coupling energy = ω²: so the mesh shares are ≤ 1 and
  // on a train with rigid bearings and no couplings the torsional mesh modes hold it all.
  const Scene s = io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/n3_trihelical.toml");
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  for (const auto& c : classify_modes(system, modes)) {
    double sum = 0.0;
    for (double share : c.mesh_energy_share) sum += share;
    EXPECT_LE(sum, 1.0 + 1e-9);
  }
}

TEST(Classify, RawEntriesDifferFromArcLengthsOnlyInScale) {
  const Scene s = io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/n3_trihelical.toml");
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  ClassifyOptions raw;
  raw.arc_length = false;
  const auto a = classify_modes(system, modes), b = classify_modes(system, modes, raw);
  // Raw radians of a 40 mm pinion are 25 times its arc lengths: rotations weigh more raw, so
  // some mode must list a rotation family under raw entries that arc lengths leave out.
  bool differs = false;
  for (int r = 0; r < modes.n_modes(); ++r) {
    EXPECT_EQ(a[r].dominant, b[r].dominant);  // energy shares do not depend on the option
    differs |= a[r].locations[2].size() != b[r].locations[2].size() ||
               a[r].locations[3].size() != b[r].locations[3].size();
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace gearvib::lumped
