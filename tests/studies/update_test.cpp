// gearvib update: the lumped stiffnesses enter K linearly; a fit to the modes of the same scene with
// known factors recovers them; the FE model ignores [effective]; the updated scene's text keeps
// what the user wrote; on a soft gear disc the fitted model passes more modes than the scene.
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "../fem/fem_test_support.hpp"
#include "gearvib/fem/problem.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/effective.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/mode_sets.hpp"
#include "gearvib/studies/update.hpp"
#include "gearvib/studies/update_report.hpp"

namespace gearvib::test {
namespace {

/// An n = 2 scene with a 3-element Timoshenko counter-shaft, tilt bearings on every body.
std::string two_mesh_scene(const std::string& extra = "") {
  std::string body = "  teeth = 40\n  pitch_radius = 0.06\n  face_width = 0.02\n"
                     "  bearing = { x = 2.0e8, y = 5.0e8, z = 4.0e8, tilt = [3.0e5, 2.0e5] }\n";
  return "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[engine]\ninertia = 0.05\ntorsional_stiffness = 3.0e3\n[load]\ninertia = 0.2\ntorsional_stiffness = 2.0e3\n"
         "[[mesh]]\nrotation = \"cw\"\npressure_angle = 20.0\nhelix_angle = 10.0\nstiffness = 4.0e8\n"
         "  [mesh.pinion]\n" + body + "  [mesh.gear]\n" + body +
         "[[mesh]]\nposition_angle = 40.0\npressure_angle = 20.0\nstiffness = 6.0e8\n"
         "  [mesh.pinion]\n" + body + "  [mesh.gear]\n" + body +
         "[[countershaft]]\nlength = 0.15\ndiameter = 0.035\nmodel = \"timoshenko\"\nelements = 3\n" + extra;
}

TEST(Update, EveryStiffnessEntersKLinearly) {
  const lumped::Scene scene = io::parse_scene(two_mesh_scene(), "s.toml");
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const auto keys = lumped::stiffness_keys(scene);
  EXPECT_EQ(keys.size(), 2u * 11u + 3u + 2u);
  for (const auto& key : keys) {  // each key read back from its path is itself
    const lumped::StiffnessKey back = lumped::stiffness_key(scene, key.path);
    EXPECT_EQ(back.kind, key.kind) << key.path;
    EXPECT_EQ(back.index, key.index) << key.path;
    EXPECT_EQ(back.direction, key.direction) << key.path;
  }
  for (const char* bad : {"mesh[0].stiffness", "mesh[01].stiffness", "mesh[3].stiffness", "mesh[1].gear.bearing.tilt[3]",
                          "countershaft[2].bending_stiffness", "mesh[1].gear.bearing.", "engine.inertia"})
    EXPECT_THROW(lumped::stiffness_key(scene, bad), std::invalid_argument) << bad;
  for (const auto& key : keys) {
    lumped::GearTrain zero = train, two = train;
    lumped::scale_stiffness(zero, key, 0.0);
    lumped::scale_stiffness(two, key, 2.0);
    EXPECT_DOUBLE_EQ(lumped::stiffness_of(two, key), 2.0 * lumped::stiffness_of(train, key)) << key.path;
    const Eigen::MatrixXd k0 = lumped::assemble(zero).stiffness, k1 = lumped::assemble(train).stiffness,
                          k2 = lumped::assemble(two).stiffness;
    EXPECT_GT((k1 - k0).norm(), 0.0) << key.path;
    EXPECT_LE((k2 - 2.0 * k1 + k0).norm(), 1e-12 * k1.norm()) << key.path;
  }
}

TEST(Update, RecoversKnownFactorsFromTheModesOfTheChangedScene) {
  const std::map<std::string, double> changed{{"mesh[1].stiffness", 0.8},
                                              {"mesh[2].gear.bearing.y", 1.3},
                                              {"countershaft[1].bending_stiffness", 1.5},
                                              {"countershaft[1].torsional_stiffness", 0.9},
                                              {"engine.torsional_stiffness", 0.7}};
  const lumped::Scene scene = io::parse_scene(two_mesh_scene(), "s.toml");
  lumped::Scene truth = scene;
  for (const auto& [key, factor] : changed) truth.effective.factors.emplace_back(key, factor);
  const lumped::System target_system = lumped::assemble(lumped::make_gear_train(truth));
  const lumped::System springs = lumped::assemble_springs(lumped::make_gear_train(scene));
  const compare::ModeSet targets = studies::lumped_mode_set(target_system, lumped::solve_modes(target_system), springs.full_coordinates);
  const Eigen::MatrixXd weight = springs.mass.asDiagonal();

  studies::UpdateOptions o;
  o.regularisation = 0.0, o.deadband = 0.0;  // exact data: nothing to regularise, every difference fitted
  for (const auto& [key, factor] : changed) o.parameters.push_back(key);
  for (const char* unchanged : {"mesh[2].stiffness", "mesh[1].pinion.bearing.tilt[1]", "countershaft[1].axial_stiffness",
                                "load.torsional_stiffness"})
    o.parameters.push_back(unchanged);
  const studies::Update u = studies::fit_parameters(scene, targets, springs.full_coordinates, weight, o);
  ASSERT_EQ(u.status, Status::success) << u.message;
  EXPECT_GE(u.modes.size(), 20u);
  for (const auto& p : u.parameters) {
    const double expected = changed.count(p.key.path) ? changed.at(p.key.path) : 1.0;
    EXPECT_NEAR(p.factor, expected, 1e-6 * expected) << p.key.path;
    EXPECT_EQ(p.fate, studies::UpdatedParameter::Fate::fitted) << p.key.path;
  }
  for (const auto& m : u.modes) EXPECT_NEAR(m.after_hz, m.fe_hz, 1e-8 * m.fe_hz) << "mode " << m.fe_mode;
  EXPECT_EQ(u.singular_values.size(), 9);

  // Started from the truth, nothing moves, and the fit reads the factors of the scene's [effective].
  const studies::Update again = studies::fit_parameters(truth, targets, springs.full_coordinates, weight, o);
  for (const auto& p : again.parameters) {
    const double expected = changed.count(p.key.path) ? changed.at(p.key.path) : 1.0;
    EXPECT_NEAR(p.factor, expected, 1e-9 * expected) << p.key.path;
  }
}

TEST(Update, NamesAStiffnessTheModesCannotSeeOrThatIsZero) {
  // A spur pair whose pinion has no tilt bearings: its tilt keys are zero in the scene and stay so,
  // and its axial bearings carry no strain energy in any mode the mesh drives.
  lumped::Scene without = io::parse_scene(stiff_pair_scene(2.06e15), "pair.toml");
  without.meshes[0].pinion.bearing.tilt = {0.0, 0.0};
  without.meshes[0].helix_angle = 0.0;
  const lumped::System system = lumped::assemble(lumped::make_gear_train(without));
  const lumped::System springs = lumped::assemble_springs(lumped::make_gear_train(without));
  compare::ModeSet targets = studies::lumped_mode_set(system, lumped::solve_modes(system), springs.full_coordinates);
  // The two lowest flexible modes (torsional, in the plane of the line of action).
  targets.frequencies_hz = targets.frequencies_hz.head(targets.n_rigid + 2).eval();
  targets.shapes = targets.shapes.leftCols(targets.n_rigid + 2).eval();
  const studies::Update u = studies::fit_parameters(without, targets, springs.full_coordinates, springs.mass.asDiagonal(), {});
  ASSERT_NE(u.status, Status::failed) << u.message;
  std::map<std::string, studies::UpdatedParameter::Fate> fate;
  for (const auto& p : u.parameters) fate[p.key.path] = p.fate;
  EXPECT_EQ(fate.at("mesh[1].pinion.bearing.tilt[1]"), studies::UpdatedParameter::Fate::zero);
  EXPECT_EQ(fate.at("mesh[1].gear.bearing.x"), studies::UpdatedParameter::Fate::unseen);
  for (const auto& p : u.parameters)
    if (p.fate != studies::UpdatedParameter::Fate::fitted) EXPECT_EQ(p.after, p.before) << p.key.path;
}

TEST(Update, TheFeModelIgnoresTheEffectiveFactors) {
  const std::string text = stiff_pair_scene(2.0e11);
  const lumped::Scene scene = io::parse_scene(text, "pair.toml");
  std::string factors = "[effective]\n[effective.factors]\n";
  for (const auto& key : lumped::stiffness_keys(scene)) factors += "\"" + key.path + "\" = 0.37\n";
  const lumped::Scene updated = io::parse_scene(text + factors, "pair.toml");
  ASSERT_EQ(updated.effective.factors.size(), lumped::stiffness_keys(scene).size());
  // The lumped model changes ...
  EXPECT_GT((lumped::assemble(lumped::make_gear_train(updated)).stiffness - lumped::assemble(lumped::make_gear_train(scene)).stiffness).norm(), 0.0);
  // ... the FE problem does not, to the bit.
  const fem::MeshedScene a = fem::mesh_scene(scene, "pair.toml", {});
  const fem::MeshedScene b = fem::mesh_scene(updated, "pair.toml", {});
  EXPECT_EQ(a.problem.extra_stiffness, b.problem.extra_stiffness);
  EXPECT_EQ(a.problem.extra_mass, b.problem.extra_mass);
  EXPECT_EQ(a.problem.gear_mesh_stiffness, b.problem.gear_mesh_stiffness);
  EXPECT_EQ(a.problem.mesh.nodes, b.problem.mesh.nodes);
  const fem::Solution fa = fem::solve(a.problem, {}), fb = fem::solve(b.problem, {});
  ASSERT_EQ(fa.frequencies_hz.size(), fb.frequencies_hz.size());
  EXPECT_EQ(fa.frequencies_hz, fb.frequencies_hz);
}

TEST(Update, TheUpdatedSceneKeepsWhatTheUserWroteAndReplacesItsOwnTable) {
  const std::string original = "# my comment\n" + two_mesh_scene("# shaft note\n") +
                               "[effective]\norigin = \"old\"\n[effective.factors]\n\"mesh[1].stiffness\" = 0.5\n"
                               "[operating]\ninput_speed_rpm = 1500.0  # kept\n";
  lumped::Effective fitted;
  fitted.origin = "gearvib update";
  fitted.factors = {{"mesh[1].stiffness", 0.25}, {"countershaft[1].bending_stiffness", 1.5}};
  const std::string text = studies::updated_scene_text(original, fitted, ".", ".");
  EXPECT_NE(text.find("# my comment\n"), std::string::npos);
  EXPECT_NE(text.find("# shaft note\n"), std::string::npos);
  EXPECT_NE(text.find("input_speed_rpm = 1500.0  # kept\n"), std::string::npos);
  EXPECT_EQ(text.find("origin = \"old\""), std::string::npos);
  const lumped::Scene back = io::parse_scene(text, "updated.toml");
  ASSERT_EQ(back.effective.factors.size(), 2u);
  EXPECT_EQ(back.effective.origin, "gearvib update");
  EXPECT_EQ(*back.input_speed_rpm, 1500.0);
  std::map<std::string, double> read(back.effective.factors.begin(), back.effective.factors.end());
  EXPECT_EQ(read.at("mesh[1].stiffness"), 0.25);
  EXPECT_EQ(read.at("countershaft[1].bending_stiffness"), 1.5);
  // Written again, the text is the same: the table and its comment are replaced, not repeated.
  EXPECT_EQ(studies::updated_scene_text(text, fitted, ".", "."), text);
}

TEST(Update, OnASoftGearDiscTheUpdatedModelPassesMoreModesAndFailsNoneThatPassed) {
  const lumped::Scene scene = io::parse_scene(stiff_pair_scene(2.0e9), "pair.toml");
  const studies::UpdateRun run = studies::update_model(scene, "pair.toml", {}, {});
  ASSERT_NE(run.update.status, Status::failed) << run.update.message;
  // A fresh comparison of the updated scene, not the update's own verdict.
  const studies::Comparison after = studies::compare_models(studies::updated_scene(scene, run.update), "updated.toml", {});
  int passed_before = 0, passed_after = 0;
  for (const auto& p : run.before.correlation.pairs) passed_before += p.pass;
  for (const auto& p : after.correlation.pairs) passed_after += p.pass;
  EXPECT_GE(passed_after, passed_before + 4);
  EXPECT_TRUE(run.regressed.empty());
  for (const auto& p : run.before.correlation.pairs)
    if (p.pass) {
      bool still = false;
      for (const auto& q : after.correlation.pairs) still |= q.lumped == p.lumped && q.pass;
      EXPECT_TRUE(still) << "lumped mode " << p.lumped + run.before.lumped.n_rigid + 1;
    }
  // The gear's tilt bearings act through the soft disc: the fit softens them most.
  std::map<std::string, double> factor;
  for (const auto& p : run.update.parameters) factor[p.key.path] = p.factor;
  EXPECT_LT(factor.at("mesh[1].gear.bearing.tilt[1]"), 0.2);
  EXPECT_LT(factor.at("mesh[1].gear.bearing.tilt[2]"), 0.5);
  // Its cost: the fit and the updated verdict against the FE solve.
  EXPECT_LT(run.update.seconds + run.verdict_seconds, run.before.fe_seconds);
}

TEST(Update, OnANearRigidPairNoParameterMovesByMoreThanOnePercent) {
  const lumped::Scene scene = io::parse_scene(stiff_pair_scene(2.06e15), "pair.toml");
  const studies::UpdateRun run = studies::update_model(scene, "pair.toml", {}, {});
  ASSERT_NE(run.update.status, Status::failed) << run.update.message;
  EXPECT_FALSE(run.update.modes.empty());
  for (const auto& p : run.update.parameters) EXPECT_NEAR(p.factor, 1.0, 0.01) << p.key.path;
  EXPECT_TRUE(run.after.pass) << run.after.summary;
  EXPECT_TRUE(run.regressed.empty());
}

TEST(Update, FromACorrelationJsonOfTheSameFeModelEqualsAFreshRun) {
  const std::string text = stiff_pair_scene(2.0e9);
  const lumped::Scene scene = io::parse_scene(text, "pair.toml");
  const auto dir = std::filesystem::temp_directory_path() / ("gearvib_update_from_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string json = (dir / "correlation.json").string();
  io::write_output(json, studies::correlation_json(studies::compare_models(scene, "pair.toml", {})), {});
  const studies::UpdateRun fresh = studies::update_model(scene, "pair.toml", {}, {});
  const studies::UpdateRun reused = studies::update_model(scene, "pair.toml", {}, {}, json);
  ASSERT_EQ(fresh.update.parameters.size(), reused.update.parameters.size());
  for (std::size_t k = 0; k < fresh.update.parameters.size(); ++k)
    EXPECT_EQ(fresh.update.parameters[k].factor, reused.update.parameters[k].factor) << fresh.update.parameters[k].key.path;
  EXPECT_EQ(fresh.after.summary, reused.after.summary);
  EXPECT_EQ(fresh.before.correlation.summary, reused.before.correlation.summary);
  // An updated scene has the same FE model: its own update may start from the same file.
  EXPECT_NO_THROW(studies::update_model(studies::updated_scene(scene, fresh.update), "pair.toml", {}, {}, json));
  // Another bearing is another FE model: refused, with the reason.
  lumped::Scene other = scene;
  other.meshes[0].gear.bearing.y *= 2.0;
  try {
    studies::update_model(other, "pair.toml", {}, {}, json);
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("it was written for another FE model"), std::string::npos) << e.what();
  }
  // A band the file's modes do not reach is refused too.
  studies::ComparisonOptions wide;
  wide.correlation.band_max_hz = 1e5;
  EXPECT_THROW(studies::update_model(scene, "pair.toml", wide, {}, json), io::InputError);
  std::filesystem::remove_all(dir);
}

TEST(Update, RefusesACalibratedSceneAndAMisspeltParameter) {
  const lumped::Scene scene = io::parse_scene(stiff_pair_scene(2.06e15), "pair.toml");
  studies::UpdateOptions o;
  o.parameters = {"mesh[1].gear.bearing.tlt[1]"};
  try {
    studies::update_model(scene, "pair.toml", {}, o);
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'mesh[1].gear.bearing.tilt[1]'"), std::string::npos) << e.what();
  }
  o.parameters.clear();
  o.regularisation = -1.0;
  EXPECT_THROW(studies::update_model(scene, "pair.toml", {}, o), io::InputError);
}

}  // namespace
}  // namespace gearvib::test
