// The studies as library functions on cheap inputs: a convergence ladder on a free beam, a
// comparison whose failure has a known reason, the diagnosis helpers and the options' checks.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "../fem/fem_test_support.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/comparison.hpp"
#include "gearvib/studies/convergence.hpp"
#include "gearvib/studies/convergence_report.hpp"
#include "gearvib/studies/diagnosis.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/assumptions.hpp"

namespace gearvib::test {
namespace {

constexpr double kLength = 0.5, kRadius = 0.025;  // L/d = 10

studies::Ladder beam_ladder() {
  studies::Ladder ladder;
  ladder.source = "free beam";
  // Facets per circle as the beam tests use them (coarser sizes would saturate on the curvature).
  ladder.problem = [](int order, double h) {
    return free_problem(cylinder_mesh(kLength, kRadius, h, h > 1.5 * kRadius ? 12 : 18), order, 900.0);
  };
  return ladder;  // no fitted coordinates: modes matched by order
}

TEST(ConvergenceStudy, TwoSizeLadderOnAFreeBeamApproachesTimoshenkoAndTakesTheFinestRunAsLimit) {
  studies::ConvergenceOptions o;
  o.sizes = {2.0 * kRadius, kRadius};
  o.orders = {2};
  o.modes = 2;
  o.warm_up = false;
  const studies::Convergence c = studies::converge(beam_ladder(), o);
  ASSERT_EQ(c.status, Status::success) << c.message;
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_FALSE(c.extrapolated);  // two sizes: no Richardson
  EXPECT_FALSE(c.matched_by_shape);
  EXPECT_FALSE(c.lumped.has_value());
  EXPECT_EQ(c.modes, 2);
  EXPECT_GT(c.runs[0].h_rep, c.runs[1].h_rep);
  EXPECT_LT(c.runs[0].dofs, c.runs[1].dofs);
  const double beam = timoshenko_bending_hz(kLength, kRadius, steel(), /*clamped=*/false)(0);
  for (int i = 0; i < 2; ++i) {  // the first bending pair (x-y and x-z)
    EXPECT_EQ(c.limits[static_cast<std::size_t>(i)].limit, c.runs[1].frequency_hz(i));
    EXPECT_EQ(c.limit_notes[static_cast<std::size_t>(i)], "finest run");
    EXPECT_LT(std::abs(c.limits[static_cast<std::size_t>(i)].limit - beam) / beam, 0.01);
    // The coarse run is further from the beam, and its error is what the table reports.
    const double coarse = c.runs[0].frequency_hz(i);
    EXPECT_GT(std::abs(coarse - beam), std::abs(c.limits[static_cast<std::size_t>(i)].limit - beam));
    EXPECT_NEAR(c.relative_error(coarse, i), (coarse - c.limits[static_cast<std::size_t>(i)].limit) / c.limits[static_cast<std::size_t>(i)].limit, 1e-15);
  }
  // two sizes cannot be extrapolated: the finest run stands for the limit, and its uncertainty
  // is not available, not zero
  EXPECT_FALSE(c.extrapolated);
  for (const auto& l : c.limits) EXPECT_TRUE(std::isnan(l.uncertainty));
  const std::string md = studies::convergence_markdown(c);
  EXPECT_NE(md.find(" | n/a | finest run |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| 0 | finest run"), std::string::npos) << md;
  EXPECT_NE(studies::convergence_json(c).find("\"uncertainty_hz\": null"), std::string::npos);
  EXPECT_NE(md.find("matched by their order"), std::string::npos) << md;
  EXPECT_NE(md.find("| FE P2 | 50 |"), std::string::npos) << md;  // sizes in mm
  const std::string csv = studies::convergence_csv(c);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 2) << csv;  // header + runs × modes
}

TEST(ConvergenceStudy, TheDefaultLadderTakesSizesWhoseMeshesDiffer) {
  // n = 1 at its default size: asked 20 and 14.1 mm mesh to nearly the same cells (the curvature
  // sizing saturates), so the default ladder skips 14.1 mm for a finer rung
  const lumped::Scene scene = io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/n1_spur_pair.toml");
  studies::ConvergenceOptions o;
  o.orders = {1};
  o.modes = 2;
  const studies::Convergence c = studies::scene_convergence(scene, "n1_spur_pair.toml", o);
  ASSERT_EQ(c.status, Status::success) << c.message;
  ASSERT_EQ(c.runs.size(), 3u);
  for (std::size_t k = 1; k < c.runs.size(); ++k) EXPECT_LT(c.runs[k].h_rep * 1.15, c.runs[k - 1].h_rep) << k;
  EXPECT_TRUE(c.extrapolated);
  for (const auto& l : c.limits) EXPECT_GE(l.uncertainty, 0.0);
}

TEST(ConvergenceStudy, OptionsNameTheFieldTheyRefuse) {
  studies::ConvergenceOptions o;
  o.orders = {3};
  try {
    o.validate();
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key_path(), "ConvergenceOptions::orders");
    EXPECT_EQ(std::string(e.what()), "ConvergenceOptions::orders = 3: an element order is 1 or 2");
  }
  o = {};
  o.sizes = {0.01, -1.0};
  EXPECT_THROW(o.validate(), io::InputError);
  o = {};
  o.fe.residual_tolerance = 0.0;
  try {
    o.validate();
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key_path(), "SolveOptions::residual_tolerance");
  }
}

lumped::Scene pair_scene(double gear_modulus) { return io::parse_scene(stiff_pair_scene(gear_modulus), "pair.toml"); }

TEST(ComparisonStudy, ASoftFeGearFailsAndTheReasonNamesTheGearBody) {
  studies::ComparisonOptions o;
  const studies::Comparison stiff = studies::compare_models(pair_scene(2.06e15), "pair.toml", o);
  ASSERT_TRUE(stiff.complete()) << stiff.fe.message;
  EXPECT_TRUE(stiff.correlation.pass) << stiff.correlation.summary;
  EXPECT_EQ(stiff.correlation.pairs.size(), 13u);

  const studies::Comparison soft = studies::compare_models(pair_scene(2.06e9), "pair.toml", o);
  ASSERT_TRUE(soft.complete()) << soft.fe.message;
  EXPECT_FALSE(soft.correlation.pass);
  // The lumped model is the same: the failure is all on the FE side, in the soft gear (gear1).
  EXPECT_EQ(soft.lumped.frequencies_hz, stiff.lumped.frequencies_hz);
  int failed = 0, gear_named = 0;
  for (const auto& p : soft.correlation.pairs) {
    if (p.pass) continue;
    ++failed;
    EXPECT_FALSE(p.reason.empty());
    if (p.reason.find("gear_1") != std::string::npos || p.reason.find("gear1") != std::string::npos) ++gear_named;
  }
  EXPECT_GT(failed, 0);
  EXPECT_GT(gear_named, 0) << studies::correlation_table(soft);
  const std::string json = studies::correlation_json(soft);
  EXPECT_NE(json.find("\"pass\": false"), std::string::npos);
}

TEST(ComparisonStudy, ACapShortOfTheBandLeavesModesNotCheckedAndTheAutomaticRequestReachesIt) {
  studies::ComparisonOptions capped;
  capped.fe_modes = 4;
  const studies::Comparison c = studies::compare_models(pair_scene(2.06e15), "pair.toml", capped);
  ASSERT_TRUE(c.complete());
  EXPECT_FALSE(c.correlation.pass);
  EXPECT_FALSE(c.correlation.not_checked.empty());
  EXPECT_TRUE(c.fe_capped);
  EXPECT_EQ(c.fe_requests, std::vector<int>{4});
  EXPECT_GT(c.fe_modes_needed, 4);
  ASSERT_FALSE(c.cause_ranking.empty());
  EXPECT_EQ(c.cause_ranking.front().second, static_cast<int>(c.correlation.not_checked.size()));

  lumped::Scene few = pair_scene(2.06e15);
  few.fem.modes = 2;  // the automatic request starts from the band, not from this
  const studies::Comparison a = studies::compare_models(few, "pair.toml", studies::ComparisonOptions{});
  ASSERT_TRUE(a.complete());
  EXPECT_TRUE(a.correlation.not_checked.empty()) << a.correlation.summary;
  EXPECT_TRUE(a.correlation.pass) << a.correlation.summary;
  EXPECT_FALSE(a.fe_capped);
}

TEST(Assumptions, AQuasiRigidShaftDiffersFromTheFeSolidAndATimoshenkoOneDoesNot) {
  const std::string dir = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";
  const lumped::Scene n3 = io::read_scene(dir + "n3_trihelical.toml");
  const auto rigid = studies::model_assumptions(n3);
  const auto timoshenko = studies::model_assumptions(lumped::with_shaft_model(n3, lumped::ShaftModel::timoshenko));
  const auto find = [](const std::vector<studies::Assumption>& all, const std::string& component) {
    for (const auto& a : all)
      if (a.component.name == component) return a;
    ADD_FAILURE() << component;
    return studies::Assumption{};
  };
  EXPECT_TRUE(find(rigid, "countershaft1").differs);
  EXPECT_EQ(find(rigid, "countershaft1").difference, "quasi-rigid in the lumped model, elastic in the FE");
  EXPECT_FALSE(find(timoshenko, "countershaft2").differs);
  EXPECT_TRUE(find(rigid, "gear2").differs);  // rim coupling: an elastic disc
  lumped::Scene body = n3;
  body.fem.coupling_surface = lumped::CouplingSurface::body;
  EXPECT_FALSE(find(studies::model_assumptions(body), "gear2").differs);
  EXPECT_FALSE(find(studies::model_assumptions(body), "bearings").differs);
}

TEST(StrainEnergy, TheSharesOfEveryComponentAddUpToTheModesStrainEnergy) {
  // An independent check of the split: Σ over bearings, meshes, couplings and shaft elements of
  // k·(deformation)² equals φᵀKφ = ω² for a mass-normalised mode, with both shaft models.
  const std::string dir = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";
  for (const char* name : {"n2_dual_mesh.toml", "n3_trihelical.toml", "n3_mixed_shafts.toml"}) {
    const lumped::Scene scene = io::read_scene(dir + name);
    const lumped::GearTrain train = lumped::make_gear_train(scene);
    const lumped::System system = lumped::assemble(train);
    const lumped::ModalResult modes = lumped::solve_modes(system);
    for (int m = modes.n_rigid; m < modes.n_modes(); ++m) {
      double sum = 0.0;
      for (const auto& e : studies::strain_energy_shares(train, system, modes, m)) sum += e.share;
      EXPECT_NEAR(sum, 1.0, 1e-7) << name << " mode " << m + 1;
    }
  }
}

TEST(ShaftStiffness, TheLumpedShaftAgainstItselfHasRatioOneAndAQuasiRigidOneIsInfinite) {
  // The lumped model's own shaft stiffness, condensed onto the body coordinates, given as the
  // "FE" matrix: every ratio is 1. An independent route to the same numbers: K of the whole
  // model minus its springs, with the inner nodes condensed out by a dense Schur complement.
  const std::string dir = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";
  lumped::Scene scene = io::read_scene(dir + "n2_dual_mesh.toml");
  scene.countershafts[0].elements = 4;  // a Timoshenko shaft with 3 inner nodes to condense out
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const lumped::System system = lumped::assemble(train), springs = lumped::assemble_springs(train);
  std::map<std::string, int> full_row;
  for (int r = 0; r < system.n_full_dofs(); ++r) full_row[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
  // Timoshenko shafts: T = I, so the solved coordinates are the full ones.
  ASSERT_EQ(system.n_dofs(), system.n_full_dofs());
  Eigen::MatrixXd k_shafts = system.stiffness;
  std::vector<int> outer, inner;  // rows on springs.full_coordinates, and the inner nodes
  for (const auto& c : springs.full_coordinates) outer.push_back(full_row.at(c.label));
  for (int r = 0; r < system.n_full_dofs(); ++r)
    if (std::find(outer.begin(), outer.end(), r) == outer.end()) inner.push_back(r);
  for (std::size_t a = 0; a < outer.size(); ++a)
    for (std::size_t b = 0; b < outer.size(); ++b) k_shafts(outer[a], outer[b]) -= springs.stiffness(a, b);
  const auto block = [&](const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd m(rows.size(), cols.size());
    for (std::size_t a = 0; a < rows.size(); ++a)
      for (std::size_t b = 0; b < cols.size(); ++b) m(a, b) = k_shafts(rows[a], cols[b]);
    return m;
  };
  const Eigen::MatrixXd kio = block(inner, outer);
  const Eigen::MatrixXd condensed = block(outer, outer) - kio.transpose() * block(inner, inner).ldlt().solve(kio);
  const auto table = studies::shaft_stiffness(train, condensed, springs.full_coordinates);
  ASSERT_EQ(table.size(), 4u);  // axial, torsion, bending, tilt of countershaft1
  for (const auto& k : table) {
    ASSERT_TRUE(k.lumped.has_value()) << to_string(k.direction);
    EXPECT_NEAR(k.ratio, 1.0, 1e-8) << to_string(k.direction);
    EXPECT_GT(k.fe, 0.0);
  }
  // The same shaft made quasi-rigid: bending and tilt are rigid in the lumped model (ratio 0).
  const lumped::GearTrain rigid = lumped::make_gear_train(lumped::with_shaft_model(scene, lumped::ShaftModel::rigid));
  const auto rigid_table = studies::shaft_stiffness(rigid, condensed, springs.full_coordinates);
  ASSERT_EQ(rigid_table.size(), 4u);
  EXPECT_TRUE(rigid_table[0].lumped.has_value());  // axial EA/L
  EXPECT_FALSE(rigid_table[2].lumped.has_value());  // bending
  EXPECT_EQ(rigid_table[2].ratio, 0.0);
}

TEST(ComparisonStudy, OptionsNameTheFieldTheyRefuse) {
  studies::ComparisonOptions o;
  o.correlation.mac_floor = 1.5;
  try {
    o.validate();
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "CorrelationOptions::mac_floor = 1.5: must lie in [0, 1]");
  }
  o = {};
  o.diagnosis.rigidity = -0.1;
  EXPECT_THROW(o.validate(), io::InputError);
}

TEST(Diagnosis, WhereShapesDifferNamesTheBodyAndWhetherRotationsCarryIt) {
  const std::vector<lumped::Coordinate> labels{{"pinion1.u_y", lumped::Family::transverse},
                                               {"pinion1.theta_y", lumped::Family::tilt},
                                               {"gear1.u_y", lumped::Family::transverse},
                                               {"gear1.theta_y", lumped::Family::tilt}};
  const Eigen::MatrixXd w = Eigen::Vector4d(1.0, 0.01, 2.0, 0.02).asDiagonal();
  Eigen::VectorXd lumped(4), fe(4);
  lumped << 1.0, 0.0, 0.5, 1.0;
  fe << 1.0, 0.0, 0.5, 3.0;  // only gear1's tilt differs before normalisation
  // By hand: |l|²_w = 1.52, |f|²_w = 1.68; d = l/√1.52 − f/√1.68 holds w-weighted 0.00157 at
  // pinion1.u_y, 0.00078 at gear1.u_y and 0.0452 at gear1.theta_y: gear1 has 96.7 %, in rotations.
  const std::string s = studies::where_shapes_differ(lumped, -fe, w, labels);  // a sign flip does not matter
  EXPECT_EQ(s, "the shapes differ most at gear1 (97 % of the difference, in its rotations)");
}

}  // namespace
}  // namespace gearvib::test
