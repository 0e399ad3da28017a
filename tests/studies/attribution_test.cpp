// Attribution by substitution: on a pair with a very soft gear disc the blame falls on that
// gear's path, on a near-rigid pair nothing moves, every pair keeps the two identities
// (delta = stiffness + remainder, stiffness = Σ attribution + interaction), and on elastic
// counter-shafts the shafts or the hub paths carry the failed modes (the heavy cases).
#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "../fem/fem_test_support.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/comparison.hpp"
#include <nlohmann/json.hpp>

namespace gearvib::test {
namespace {

using Kind = studies::Component::Kind;

studies::Comparison compare_pair(double gear_modulus) {
  return studies::compare_models(io::parse_scene(stiff_pair_scene(gear_modulus), "pair.toml"), "pair.toml", {});
}

/// The identities on every pair with an attribution, in the library and in the JSON; returns
/// how many pairs had one.
int check_identities(const studies::Comparison& run) {
  int attributed = 0;
  for (std::size_t k = 0; k < run.correlation.pairs.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    const auto& a = run.attribution.pairs.at(k);
    if (p.fe < 0 || !run.split[k].known()) continue;
    EXPECT_FALSE(a.stiffness.empty()) << "pair " << k;
    double sum = 0.0;
    for (const auto& d : a.stiffness)
      if (d.delta == d.delta) sum += d.delta;
    EXPECT_NEAR(run.split[k].stiffness + run.split[k].remainder, p.delta, 1e-12);
    EXPECT_NEAR(sum + a.interaction, run.split[k].stiffness, 1e-12);
    ++attributed;
  }
  const auto j = nlohmann::json::parse(studies::correlation_json(run));
  for (const auto& p : j["pairs"]) {
    if (p["delta_stiffness"].is_null() || p["delta_interaction"].is_null()) continue;
    double sum = 0.0;
    for (const auto& a : p["attribution"])
      if (!a["delta"].is_null()) sum += a["delta"].get<double>();
    EXPECT_NEAR(p["delta_stiffness"].get<double>() + p["delta_remainder"].get<double>(), p["delta"].get<double>(), 1e-12);
    EXPECT_NEAR(sum + p["delta_interaction"].get<double>(), p["delta_stiffness"].get<double>(), 1e-12);
  }
  return attributed;
}

/// Every failed pair whose |Δf| exceeds `large` and whose stiffness part outweighs its remainder
/// (a mode the disc's own inertia and modes carry has no stiffness to blame): its first
/// attribution is one of `expected` and carries at least half of Δf, with the same sign.
/// Returns how many it checked.
int check_first(const studies::Comparison& run, double large, const std::function<bool(const studies::ComponentDelta&)>& expected,
                double ratio_below = 0.0) {
  int checked = 0;
  for (std::size_t k = 0; k < run.correlation.pairs.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    if (p.pass || p.fe < 0 || std::abs(p.delta) < large) continue;
    if (run.split[k].known() && std::abs(run.split[k].remainder) > std::abs(run.split[k].stiffness)) continue;
    const auto& a = run.attribution.pairs.at(k).stiffness;
    if (a.empty()) {
      ADD_FAILURE() << "mode " << p.lumped + run.lumped.n_rigid + 1 << " has no attribution";
      continue;
    }
    const auto& first = a.front();
    EXPECT_TRUE(expected(first)) << "mode " << p.lumped + run.lumped.n_rigid + 1 << ": " << first.component.name;
    EXPECT_GE(first.delta / p.delta, 0.5) << "mode " << p.lumped + run.lumped.n_rigid + 1 << ": " << first.component.name << " "
                                          << first.delta << " of " << p.delta;
    if (ratio_below > 0.0) {
      EXPECT_TRUE(first.ratio.has_value()) << first.component.name;
      if (first.ratio) EXPECT_LT(*first.ratio, ratio_below) << first.component.name;
    }
    ++checked;
  }
  return checked;
}

TEST(Attribution, AVerySoftGearDiscIsBlamedOnThatGearsPathAndTheIdentitiesHold) {
  // The gear's disc 1e6x softer than the rest (E = 2 GPa against 2e15): its bearings act
  // through it, so the modes in those bearings fail by +100 % and more.
  const studies::Comparison run = compare_pair(2.0e9);
  ASSERT_TRUE(run.complete());
  EXPECT_FALSE(run.correlation.pass);
  EXPECT_GE(check_identities(run), 3);
  // The soft gear's path: its hub path, or mesh 1 whose k_eff holds its disc between mass and teeth.
  const auto soft_gear = [](const studies::ComponentDelta& d) {
    return (d.component.kind == Kind::hub_path && d.component.index == 1) || d.component.kind == Kind::mesh;
  };
  EXPECT_GE(check_first(run, 0.1, soft_gear), 2);
  // The ranking names the measured component, the first next step is that gear's hub path (the
  // most Δf removed), and no sentence calls the bearings alike.
  bool ranked = false;
  for (const auto& [suspect, modes] : run.cause_ranking) ranked = ranked || suspect.rfind("gear1 hub path", 0) == 0;
  EXPECT_TRUE(ranked);
  ASSERT_FALSE(run.next_steps.empty());
  EXPECT_EQ(run.next_steps.front().component.kind, Kind::hub_path);
  EXPECT_EQ(run.next_steps.front().component.index, 1);
  EXPECT_GT(run.next_steps.front().delta, 1.0);
  const std::string text = studies::correlation_table(run);
  EXPECT_EQ(text.find("alike"), std::string::npos) << text;
  EXPECT_NE(text.find("measured by substituting"), std::string::npos);
  // The bearing paths in the stiffness table: the soft gear's tilt far below 1, the pinion's at 1.
  bool gear_tilt = false;
  for (const auto& k : run.stiffness)
    if (k.component.kind == Kind::bearings_of_body && k.direction == studies::Direction::tilt) {
      if (k.component.index == 1) {
        EXPECT_LT(k.ratio, 0.5);
        gear_tilt = true;
      } else {
        EXPECT_NEAR(k.ratio, 1.0, 1e-3);
      }
    }
  EXPECT_TRUE(gear_tilt);
}

TEST(Attribution, OnANearRigidPairNoSubstitutionMovesAFrequency) {
  const studies::Comparison run = compare_pair(2.06e15);
  ASSERT_TRUE(run.complete());
  EXPECT_TRUE(run.correlation.pass) << run.correlation.summary;
  EXPECT_GE(check_identities(run), 10);
  for (const auto& a : run.attribution.pairs)
    for (const auto& d : a.stiffness) {
      ASSERT_TRUE(d.delta == d.delta) << d.component.name;
      EXPECT_LT(std::abs(d.delta), 0.005) << d.component.name;
    }
  // A disc that is rigid in the lumped model has no ratio in the JSON.
  const auto j = nlohmann::json::parse(studies::correlation_json(run));
  int discs = 0;
  for (const auto& k : j["stiffness"])
    if (k["direction"] == "body to teeth") {
      EXPECT_TRUE(k["ratio"].is_null());
      ++discs;
    }
  EXPECT_EQ(discs, 2);
}

/// A scene of the repository with every counter-shaft a Timoshenko beam of `elements` elements.
lumped::Scene elastic_shafts(const std::string& name, int elements) {
  lumped::Scene scene = io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/" + name);
  for (auto& c : scene.countershafts) c.model = lumped::ShaftModel::timoshenko, c.elements = elements;
  return scene;
}

TEST(AttributionHeavy, ElasticCounterShaftsOnN3AreBlamedOnTheShaftsAndTheCalibratedModelPassesMore) {
  studies::ComparisonOptions o;
  o.correlation.band_max_hz = 9900.0;
  const studies::Comparison run = studies::compare_models(elastic_shafts("n3_trihelical.toml", 6), "n3.toml", o);
  ASSERT_TRUE(run.complete());
  check_identities(run);
  const auto shaft = [](const studies::ComponentDelta& d) { return d.component.kind == Kind::countershaft && d.ratio && *d.ratio > 1.1; };
  EXPECT_GE(check_first(run, 0.03, shaft), 4);
  // The calibrated model keeps the shafts' stations and passes at least as many modes.
  int paper = 0, calibrated = 0;
  for (const auto& p : run.correlation.pairs) paper += p.pass;
  for (std::size_t k = 0; k < run.calibrated.correlation.pairs.size(); ++k)
    calibrated += run.calibrated.judged[k] && run.calibrated.correlation.pairs[k].pass;
  EXPECT_GE(calibrated, paper);
  EXPECT_EQ(run.calibrated.system.n_dofs(), run.system.n_dofs());
}

TEST(AttributionHeavy, OnN2WithSixElementShaftsTheHubPathsCarryThe30PercentModes) {
  studies::ComparisonOptions o;
  o.correlation.band_max_hz = 4762.0;
  const studies::Comparison run = studies::compare_models(elastic_shafts("n2_dual_mesh.toml", 6), "n2.toml", o);
  ASSERT_TRUE(run.complete());
  check_identities(run);
  // The counter-shaft's bodies (gear1, pinion2): their discs in series with the shaft's ends.
  const auto hub = [](const studies::ComponentDelta& d) {
    return d.component.kind == Kind::hub_path && (d.component.index == 1 || d.component.index == 2);
  };
  EXPECT_GE(check_first(run, 0.2, hub, 0.8), 2);
}

}  // namespace
}  // namespace gearvib::test
