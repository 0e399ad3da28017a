// The couplings where the physics acts and the FE-calibrated lumped model: the teeth compliance
// of a stiff disc vanishes as 1/E, a soft disc fails the paper's model but not the calibrated
// one, the calibration file reads back to the same model, and the couplings' bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <unistd.h>

#include "../fem/fem_test_support.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/fem/write_fem.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/studies/compare_report.hpp"
#include "gearvib/studies/comparison.hpp"
#include <nlohmann/json.hpp>

namespace gearvib::test {
namespace {

lumped::Scene pair(double gear_modulus, const std::string& fem_keys = "") {
  std::string text = stiff_pair_scene(gear_modulus);
  if (!fem_keys.empty()) text.replace(text.find("[fem]\n") + 6, 0, fem_keys);
  return io::parse_scene(text, "pair.toml");
}

const studies::StiffnessComparison* entry(const studies::Comparison& c, const std::string& component) {
  for (const auto& k : c.stiffness)
    if (k.component.name == component) return &k;
  return nullptr;
}

TEST(Couplings, ANearRigidPairHasKEffEqualToKmAndTheTeethComplianceFallsAs1OverE) {
  // Split coupling (the default): the bearings on hub nodes, the mesh on mesh nodes at the rims.
  const studies::Comparison rigid = studies::compare_models(pair(2.06e15), "pair.toml", {});
  ASSERT_TRUE(rigid.complete());
  const auto* mesh = entry(rigid, "mesh 1");
  ASSERT_NE(mesh, nullptr);
  EXPECT_NEAR(mesh->ratio, 1.0, 1e-3);  // k_eff = k_m
  EXPECT_DOUBLE_EQ(*mesh->lumped, 4.0e8);
  // The gear disc's hub-to-teeth compliance along the line of action (the hub held) scales as
  // 1/E: it tends to 0 for a stiff disc (linear elasticity, the same mesh). So does the one
  // from the body's fitted motion to the teeth that the calibration uses.
  const studies::Comparison softer = studies::compare_models(pair(2.06e13), "pair.toml", {});
  ASSERT_TRUE(softer.complete());
  const double c_stiff = rigid.calibrated.solids.disc_compliance[1], c_soft = softer.calibrated.solids.disc_compliance[1];
  ASSERT_GT(c_stiff, 0.0);
  EXPECT_NEAR(c_soft / c_stiff, 100.0, 1.0);
  EXPECT_LT(c_stiff * 4.0e8, 1e-3);
  const auto teeth = [](const studies::Comparison& c) {
    const Eigen::Matrix<double, 6, 1> w = lumped::make_gear_train(c.scene).meshes[0].coupling.tail<6>();
    return w.dot(c.fe.teeth_compliance[1] * w);
  };
  EXPECT_GT(teeth(rigid), 0.0);
  EXPECT_NEAR(teeth(softer) / teeth(rigid), 100.0, 5.0);
}

TEST(ComparisonHealth, ANearRigidPairComputesFewModesAboveItsBandAndJudgesOnlyThoseItUses) {
  // Both discs 10^4 x steel: their own modes lie above 1 MHz, far above the 13 lumped modes up
  // to ~7 kHz, and converge least (far from the shift). They are not judged, and few are computed.
  const studies::Comparison run = studies::compare_models(pair(2.06e15), "pair.toml", {});
  ASSERT_TRUE(run.complete());
  EXPECT_TRUE(run.correlation.pass) << run.correlation.summary;
  EXPECT_TRUE(studies::health_warnings(run).empty()) << studies::health_warnings(run).front();
  const int above = run.fe.n_modes() - run.fe_modes_used;
  EXPECT_GE(above, 1);  // the band is seen to be reached
  EXPECT_LE(above, 8) << "FE modes computed above the band";
  ASSERT_EQ(run.fe_requests.size(), 1u);
  EXPECT_GT(run.fe.frequencies_hz(run.fe_modes_used), 50.0 * run.correlation.band_max_hz);  // the reach
}

TEST(Couplings, TheRimTiedTeethComplianceConvergesWithTheElementSize) {
  std::vector<double> c;
  for (const char* h : {"0.02", "0.014", "0.01"}) {
    std::string text = stiff_pair_scene(2.06e11);
    text.replace(text.find("element_size = 0.012"), 20, std::string("element_size = ") + h);
    text.replace(text.find("order = 1"), 9, "order = 2");
    const lumped::Scene scene = io::parse_scene(text, "pair.toml");
    const studies::Comparison run = studies::compare_models(scene, "pair.toml", {});
    ASSERT_TRUE(run.complete());
    c.push_back(run.calibrated.solids.disc_compliance[1]);
  }
  // The elements relax as h falls: the compliance grows, by less each step.
  for (double v : c) std::printf("teeth compliance %.6e m/N\n", v);
  EXPECT_GT(c[1], c[0]);
  EXPECT_GT(c[2], c[1]);
  EXPECT_LT(c[2] - c[1], c[1] - c[0]);
}

TEST(CalibratedModel, ASoftDiscFailsThePapersModelAndPassesTheCalibratedOne) {
  // A gear disc 10x softer than steel: its first disc mode lies above the modes it shifts.
  const studies::Comparison run = studies::compare_models(pair(2.0e10), "pair.toml", {});
  ASSERT_TRUE(run.complete());
  EXPECT_FALSE(run.correlation.pass) << run.correlation.summary;
  EXPECT_TRUE(run.calibrated.pass) << run.calibrated.summary;
  int judged = 0;
  for (std::size_t k = 0; k < run.calibrated.correlation.pairs.size(); ++k) judged += run.calibrated.judged[k];
  EXPECT_GE(judged, 6);
  // Every failed paper mode splits into a stiffness part and a remainder that add up to its Δf.
  int split = 0;
  for (std::size_t k = 0; k < run.correlation.pairs.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    const studies::DeltaSplit& d = run.split[k];
    if (p.pass || p.fe < 0 || !d.known()) continue;
    EXPECT_NEAR(d.stiffness + d.remainder, p.delta, 1e-12);
    ++split;
  }
  EXPECT_GE(split, 1);

  // The report draws every failed pair and unpaired FE mode; the FE pictures sample the solid
  // itself: where a body moves rigidly (rigidity near 1) the drawn nodes move as its fitted
  // rigid motion says, to within the deforming share.
  const std::string dir = (std::filesystem::temp_directory_path() / ("gearvib_shapes_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  studies::write_compare_report(run, dir);
  std::ifstream json_file(dir + "/correlation.json");
  const auto j = nlohmann::json::parse(json_file);
  std::size_t failed = run.correlation.unpaired_fe.size();
  for (const auto& p : run.correlation.pairs) failed += p.pass ? 0 : 1;
  ASSERT_EQ(j["shape_pictures"].size(), failed);
  ASSERT_GE(failed, 1u);
  for (const auto& picture : j["shape_pictures"]) {
    const std::string file = dir + "/" + picture["file"].get<std::string>();
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    std::ifstream svg_file(file);
    const std::string svg((std::istreambuf_iterator<char>(svg_file)), std::istreambuf_iterator<char>());
    EXPECT_NE(svg.find("FE mode"), std::string::npos) << file;
    EXPECT_NE(svg.find("lumped mode"), std::string::npos) << file;
  }
  std::filesystem::remove_all(dir);
  const lumped::GearTrain train = lumped::make_gear_train(run.scene);
  const io::FemOutline outline = io::fem_outline(run.fe, train);
  ASSERT_FALSE(outline.wires.empty());
  int checked = 0;
  for (int m = run.fe.n_rigid; m < run.fe.n_modes(); ++m) {
    const std::vector<io::Wire> wires = io::fem_mode_wires(run.fe, outline, m);
    for (std::size_t r = 0; r < run.fe.reference_group.size(); ++r) {
      const double rigidity = run.fe.body_rigidity(static_cast<Eigen::Index>(r), m);
      if (rigidity < 0.999) continue;
      const std::string body = train.bodies[r].name;
      const auto row = [&](const std::string& coordinate) {
        for (std::size_t k = 0; k < run.fe.coordinates.size(); ++k)
          if (run.fe.coordinates[k].label == body + "." + coordinate) return run.fe.fitted(static_cast<Eigen::Index>(k), m);
        ADD_FAILURE() << body << "." << coordinate;
        return 0.0;
      };
      const Eigen::Vector3d u(row("u_x"), row("u_y"), row("u_z")), theta(row("theta_x"), row("theta_y"), row("theta_z"));
      double largest = 0.0, error = 0.0;
      for (const io::Wire& w : wires) {
        if (w.colour != static_cast<int>(r)) continue;
        for (std::size_t k = 0; k < w.points.size(); ++k) {
          const Eigen::Vector3d rigid = u + theta.cross(w.points[k] - train.bodies[r].centre);
          largest = std::max(largest, rigid.norm());
          error = std::max(error, (w.displacement[k] - rigid).norm());
        }
      }
      ASSERT_GT(largest, 0.0);
      // (a node matched to the wrong coordinates would be off by the order of `largest`)
      EXPECT_LE(error, std::max(1e-2, 3.0 * std::sqrt(std::max(0.0, 1.0 - rigidity))) * largest) << body << " mode " << m + 1;
      ++checked;
    }
  }
  EXPECT_GE(checked, 4);
}

TEST(CalibratedModel, TheFileReadsBackToTheSameModel) {
  const studies::Comparison run = studies::compare_models(pair(2.06e11), "pair.toml", {});
  ASSERT_TRUE(run.complete());
  const std::string dir = (std::filesystem::temp_directory_path() / ("gearvib-calibration-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/calibrated.toml";
  std::ofstream(file) << lumped::calibration_text(run.calibrated.calibration);
  std::string text = stiff_pair_scene(2.06e11) + "[calibration]\nstiffness_file = \"calibrated.toml\"\n";
  std::ofstream(dir + "/scene.toml") << text;
  const lumped::Scene scene = io::read_scene(dir + "/scene.toml");
  ASSERT_TRUE(scene.calibration);
  const lumped::ModalResult modes = lumped::solve_modes(lumped::assemble(lumped::make_gear_train(scene)));
  ASSERT_EQ(modes.n_modes(), run.calibrated.modes.n_modes());
  EXPECT_EQ(modes.n_rigid, run.calibrated.modes.n_rigid);
  for (int m = modes.n_rigid; m < modes.n_modes(); ++m)
    EXPECT_NEAR(modes.frequencies_hz(m), run.calibrated.modes.frequencies_hz(m), 1e-10 * modes.frequencies_hz(m)) << m;
  // A file written for another scene is refused with the key.
  std::ofstream(dir + "/other.toml") << stiff_pair_scene(2.06e11).replace(stiff_pair_scene(2.06e11).find("teeth = 30"), 10, "teeth = 31")
                                     << "[calibration]\nstiffness_file = \"missing.toml\"\n";
  try {
    io::read_scene(dir + "/other.toml");
    ADD_FAILURE() << "a missing calibration file was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration.stiffness_file = \"missing.toml\""), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/bad.toml") << "format = \"gearvib calibrated stiffness 1\"\n";
  std::ofstream(dir + "/uses_bad.toml") << stiff_pair_scene(2.06e11) << "[calibration]\nstiffness_file = \"bad.toml\"\n";
  try {
    io::read_scene(dir + "/uses_bad.toml");
    ADD_FAILURE() << "a calibration file of another format was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format: must be \"gearvib calibrated stiffness 2\""), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Couplings, BadCouplingInputNamesTheKey) {
  const auto key_of = [](const lumped::Scene& scene) {
    try {
      fem::make_problem(scene, fem::scene_mesh(scene, "pair.toml"), "pair.toml");
    } catch (const io::InputError& e) {
      return e.key_path() + " | " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of(pair(2.06e11, "hub_radius = 0.05\n")).rfind("fem.hub_radius | pair.toml: fem.hub_radius = 0.05 m", 0), 0u);
  EXPECT_EQ(key_of(pair(2.06e11, "mesh_tie = \"patch\"\npatch_pitches = 40.0\n")).rfind("fem.patch_pitches | pair.toml: fem.patch_pitches = 40", 0), 0u);
  EXPECT_EQ(key_of(pair(2.06e11, "coupling_surface = \"bore\"\n")).rfind("fem.coupling_surface | pair.toml: fem.coupling_surface = \"bore\"", 0), 0u);
  EXPECT_EQ(key_of(pair(2.06e11, "mesh_tie = \"patch\"\n")), "accepted");
}

}  // namespace
}  // namespace gearvib::test
