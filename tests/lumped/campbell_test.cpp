// The Campbell diagram: every crossing is a speed where a harmonic of a mesh frequency equals a
// natural frequency, none is missed inside the speed range, and bad ranges are refused.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/core/error.hpp"
#include "gearvib/lumped/campbell.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace gearvib::test {
namespace {

TEST(Campbell, EveryCrossingIsAHarmonicMeetingAModeAndNoneIsMissed) {
  const lumped::Scene scene = generic_scene(3);
  const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
  const lumped::ModalResult modes = lumped::solve_modes(system);
  const auto classes = lumped::classify_modes(system, modes);
  const lumped::Campbell c = lumped::campbell(scene, modes, classes, 500.0, 8000.0, {1, 2});
  // mesh 1 at N_p,1 / 60 Hz per rpm; mesh j by the teeth ratios
  const auto ratios = lumped::mesh_frequency_ratios(scene);
  ASSERT_EQ(c.mesh_hz_per_rpm.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(c.mesh_hz_per_rpm[j], scene.meshes[0].pinion.teeth / 60.0 * ratios[j]);
  for (const auto& x : c.crossings) {
    EXPECT_NEAR(x.harmonic * c.mesh_hz_per_rpm[static_cast<std::size_t>(x.mesh)] * x.rpm, modes.frequencies_hz(x.mode),
                1e-9 * x.frequency_hz);
    EXPECT_GE(x.rpm, 500.0);
    EXPECT_LE(x.rpm, 8000.0);
    EXPECT_DOUBLE_EQ(x.mesh_energy_share, classes[static_cast<std::size_t>(x.mode)].mesh_energy_share[static_cast<std::size_t>(x.mesh)]);
  }
  // Count independently: a line k f_m,j(rpm) crosses f_r inside the range when f_r lies between its ends.
  std::size_t expected = 0;
  for (int r = modes.n_rigid; r < modes.n_modes(); ++r)
    for (double rate : c.mesh_hz_per_rpm)
      for (int k : {1, 2}) {
        const double f = modes.frequencies_hz(r);
        expected += f >= k * rate * 500.0 && f <= k * rate * 8000.0;
      }
  EXPECT_EQ(c.crossings.size(), expected);
  EXPECT_GT(expected, 10u);
  for (std::size_t k = 1; k < c.crossings.size(); ++k) EXPECT_LE(c.crossings[k - 1].rpm, c.crossings[k].rpm);
}

TEST(Campbell, RefusesARangeOrHarmonicThatMeansNothing) {
  const lumped::Scene scene = generic_scene(1);
  const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
  const lumped::ModalResult modes = lumped::solve_modes(system);
  const auto classes = lumped::classify_modes(system, modes);
  EXPECT_THROW(lumped::campbell(scene, modes, classes, 1000.0, 500.0, {1}), io::InputError);
  EXPECT_THROW(lumped::campbell(scene, modes, classes, -1.0, 500.0, {1}), io::InputError);
  EXPECT_THROW(lumped::campbell(scene, modes, classes, 0.0, 500.0, {0}), io::InputError);
  EXPECT_THROW(lumped::campbell(scene, modes, classes, 0.0, 500.0, {}), io::InputError);
}

}  // namespace
}  // namespace gearvib::test
