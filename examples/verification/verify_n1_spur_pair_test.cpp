// A model-verification test as a research group writes it with gearvib installed: load a scene,
// solve the lumped and the FE model, correlate them, and assert on the verdict and on the mode
// that transmission error excites most.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/comparison.hpp"

namespace {

TEST(VerifyN1SpurPair, LumpedModelAgreesWithTheFeModel) {
  const gearvib::lumped::Scene scene = gearvib::io::read_scene(GEARVIB_SCENE);
  const gearvib::studies::Comparison run = gearvib::studies::compare_models(scene, GEARVIB_SCENE, {});

  ASSERT_TRUE(run.complete()) << run.fe.message;
  EXPECT_TRUE(run.correlation.pass) << run.correlation.summary;
  EXPECT_TRUE(run.correlation.not_checked.empty()) << "a lumped mode in the band was left unjudged";

  // The pair whose lumped mode stores the largest share of its strain energy in the mesh (the
  // mode transmission error excites most): within the paper's ±3 %, with a matching shape.
  const auto classes = gearvib::lumped::classify_modes(run.system, run.lumped);
  ASSERT_FALSE(run.correlation.pairs.empty());
  const gearvib::compare::PairResult* most = nullptr;
  double largest = -1.0;
  for (const auto& pair : run.correlation.pairs) {
    const auto& c = classes.at(static_cast<std::size_t>(run.lumped.n_rigid + pair.lumped));
    const double share = c.mesh_energy_share.at(0);
    if (share > largest) largest = share, most = &pair;
  }
  ASSERT_NE(most, nullptr);
  EXPECT_GT(largest, 0.5) << "the mesh mode of a spur pair stores most of its strain energy in the mesh";
  EXPECT_GE(most->fe, 0) << "the mesh mode has no FE partner";
  EXPECT_LT(std::abs(most->delta), 0.03) << "lumped " << most->lumped_hz << " Hz against FE " << most->fe_hz << " Hz";
  EXPECT_GT(most->weighted_mac, 0.9);
}

}  // namespace
