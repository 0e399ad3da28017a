// The FE commands as a user runs them: gearvib mesh and gearvib fem, their outputs and exit
// codes, and that the lumped program never links deal.II or Gmsh.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../apps/run_command.hpp"
#include "fem_test_support.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/mesh_data.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::test {
namespace {

namespace fs = std::filesystem;

class FemCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gearvib_fem_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  static std::string read(const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

const std::string kScenes = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";

TEST_F(FemCli, MeshWritesAnMshFileWithTheScenesPhysicalVolumes) {
  const auto r = run_gearvib("mesh " + kScenes + "n2_dual_mesh.toml -o " + path("n2.msh") + " --element-size 0.02");
  ASSERT_EQ(r.status, 0) << r.output;
  const fem::MeshData mesh = io::read_msh(path("n2.msh"));
  for (const char* name : {"pinion_1", "gear_1", "pinion_2", "gear_2", "countershaft_1"})
    EXPECT_GT(mesh.n_cells_in(mesh.group_index(name)), 0) << name;
  EXPECT_EQ(mesh.groups.size(), 5u);
  // The shaft is fused with its two discs (one piece), the outer discs are apart: 3 pieces.
  EXPECT_EQ(fem::n_connected_pieces(mesh), 3);
  // What it prints is what the file holds: cells per body, edges and quality.
  const fem::MeshStatistics st = fem::mesh_statistics(mesh);
  EXPECT_EQ(st.all.cells, mesh.n_cells());
  EXPECT_NE(r.output.find(io::format("%9.0f", st.all.cells)), std::string::npos) << r.output;
  EXPECT_GT(st.all.worst_quality, 0.05);
  EXPECT_LE(st.all.worst_quality, 1.0);
  EXPECT_LT(st.all.min_edge, st.all.max_edge);
  EXPECT_EQ(r.output.find("saturates"), std::string::npos) << r.output;
  // A size far above what the bodies allow is said to saturate, and at what.
  const auto big = run_gearvib("mesh " + kScenes + "n1_spur_pair.toml -o " + path("n1.msh") + " --element-size 10");
  ASSERT_EQ(big.status, 0) << big.output;
  EXPECT_NE(big.output.find("warning: " + kScenes + "n1_spur_pair.toml: element size 10 m saturates: the longest edge of the mesh is 0.0"),
            std::string::npos) << big.output;
}

TEST(MeshStatistics, ARegularTetrahedronHasQualityOneAndAFlatOneNearZero) {
  fem::MeshData mesh;
  mesh.nodes = {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0.5, std::sqrt(3.0) / 6, std::sqrt(2.0 / 3.0)},
                {0.5, std::sqrt(3.0) / 6, 1e-6}};
  mesh.cells = {{{0, 1, 2, 3}}, {{0, 1, 2, 4}}};
  mesh.cell_group = {0, 1};
  mesh.groups = {{1, "regular"}, {2, "flat"}};
  const fem::MeshStatistics st = fem::mesh_statistics(mesh);
  EXPECT_NEAR(st.groups[0].worst_quality, 1.0, 1e-12);
  EXPECT_NEAR(st.groups[0].min_edge, 1.0, 1e-12);
  EXPECT_NEAR(st.groups[0].max_edge, 1.0, 1e-12);
  EXPECT_LT(st.groups[1].worst_quality, 1e-3);  // (height 1e-6)^(2/3)
  EXPECT_EQ(st.all.worst_cell, 1);
  EXPECT_EQ(st.all.cells, 2);
}

TEST_F(FemCli, FemSolvesTheExampleAndWritesJsonAndVtu) {
  const auto r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --order 1 --element-size 0.01 --modes 8 --json " +
                             path("n1.json") + " --vtu " + path("n1.vtu"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gearvib fem: factorization"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read(path("n1.json")));
  EXPECT_EQ(j["status"], "success");
  EXPECT_EQ(j["rigid_body_modes"], j["expected_rigid_body_modes"]);
  EXPECT_EQ(j["coordinates"].size(), 14u);
  EXPECT_EQ(j["coordinates"][0], "engine.theta_x");
  EXPECT_GE(j["frequencies_hz"].size(), j["rigid_body_modes"].get<std::size_t>() + 8);
  EXPECT_EQ(j["fitted_shapes"].size(), j["frequencies_hz"].size());
  EXPECT_LT(j["max_residual"].get<double>(), 1e-8);
  const std::string vtu = read(path("n1.vtu"));
  EXPECT_EQ(vtu.rfind("<?xml", 0), 0u);
  EXPECT_NE(vtu.find("Name=\"mode_01\""), std::string::npos);
  EXPECT_NE(vtu.find("Name=\"body\""), std::string::npos);
  // Each mode's frequency beside its field: the FieldData array frequency_hz, in mode order.
  const auto at = vtu.find("Name=\"frequency_hz\"");
  ASSERT_NE(at, std::string::npos);
  const auto j_vtu = nlohmann::json::parse(read(path("n1.json")));
  std::istringstream values(vtu.substr(vtu.find('>', at) + 1));
  for (const auto& f : j_vtu["frequencies_hz"]) {
    double v = -1.0;
    values >> v;
    EXPECT_NEAR(v, f.get<double>(), 1e-8 * std::max(1.0, f.get<double>()));
  }
}

TEST_F(FemCli, AMaterialOnlySceneSolvesTheFreeBodiesOfAMeshFile) {
  ASSERT_EQ(run_gearvib("mesh " + kScenes + "n1_spur_pair.toml -o " + path("pair.msh") + " --element-size 0.015").status, 0);
  const std::string scene = write("steel.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n");
  const auto r = run_gearvib("fem " + scene + " --mesh " + path("pair.msh") + " --modes 6 --order 1 -q --json " + path("free.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(read(path("free.json")));
  EXPECT_EQ(j["rigid_body_modes"], 12);  // two free discs
  EXPECT_EQ(j["coordinates"].size(), 0u);
}

TEST_F(FemCli, BadInputExitsWithStatus2AndOneLineNamingTheFile) {
  std::string mesh = "$MeshFormat\n4.1 1 8\n$EndMeshFormat\n";
  const std::string binary = write("binary.msh", mesh);
  auto r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --mesh " + binary + " -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "gearvib: error: " + binary + ":2: binary MSH files are not read: write it as ASCII "
                      "(Gmsh: Mesh.Binary = 0, or gmsh FILE -save -format msh41)\n");
  r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --json " + kScenes + "n1_spur_pair.toml -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("refusing to overwrite an input file"), std::string::npos) << r.output;
  const std::string scene = write("steel.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n");
  r = run_gearvib("fem " + scene + " -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "gearvib: error: " + scene + ": a scene of [material] only needs a mesh: give --mesh FILE.msh or [fem] mesh_file\n");
  r = run_gearvib("mesh " + kScenes + "n1_spur_pair.toml -o " + path("out.stl"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "gearvib: error: " + path("out.stl") +
                          ": the mesh file must end in .msh (Gmsh MSH 4.1) or .inp (Abaqus, for CalculiX)\n");
  EXPECT_EQ(run_gearvib("fem --modes 0 " + kScenes + "n1_spur_pair.toml").status, 2);
  // Flags say their rule in words, not as a 300-digit range.
  r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --element-size 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output.substr(0, r.output.find('\n')), "gearvib: error: --element-size: 0: must be > 0 m") << r.output;
  r = run_gearvib("compare " + kScenes + "n1_spur_pair.toml --tolrance 0.05");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output.substr(0, r.output.find('\n')), "gearvib: error: unknown option '--tolrance' of 'compare' (did you mean '--tolerance'?)") << r.output;
  // An element size one digit too small stops at once with the estimate, not after the machine
  // runs out of memory.
  const std::string n2 = kScenes + "n2_dual_mesh.toml";
  for (const std::string& command :
       {"fem " + n2 + " -q --element-size 0.0005", "compare " + n2 + " -q --element-size 0.0005",
        "mesh " + n2 + " --element-size 0.0005 -o " + path("x.msh"),
        "convergence " + n2 + " -q --sizes 0.02,0.0005 --out " + path("conv")}) {
    r = run_gearvib(command);
    EXPECT_EQ(r.status, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("n2_dual_mesh.toml: element size 0.0005 m"), std::string::npos) << command << ": " << r.output;
    EXPECT_NE(r.output.find("more than this machine's"), std::string::npos) << command << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(path("x.msh")));
}

TEST_F(FemCli, TheLumpedProgramDoesNotLinkDealIIOrGmsh) {
  FILE* pipe = popen(("ldd " + std::string(GEARVIB_EXECUTABLE)).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string libraries;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) libraries.append(buffer, n);
  pclose(pipe);
  EXPECT_NE(libraries.find("libc.so"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("deal"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("gmsh"), std::string::npos) << libraries;
  EXPECT_EQ(libraries.find("petsc"), std::string::npos) << libraries;
}

}  // namespace
}  // namespace gearvib::test

namespace gearvib::test {
namespace {

std::string pair_scene(double gear_modulus) { return stiff_pair_scene(gear_modulus); }

TEST_F(FemCli, CompareFailsWhenTheFeModesStopBeforeTheBandAndNamesTheModesLeftOut) {
  // n = 1: lumped mode 14 (6720 Hz) holds most of the mesh strain energy; nine FE modes stop
  // below it. The verdict covers every lumped mode, so it fails and says which.
  auto r = run_gearvib("compare " + kScenes + "n1_spur_pair.toml --modes 9 --json " + path("capped.json"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("not checked: lumped modes 14 (6720 Hz)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--modes "), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read(path("capped.json")));
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_EQ(j["not_checked"], nlohmann::json::array({14}));
  EXPECT_GT(j["fe_modes_needed"].get<int>(), 9);
  // Without the cap the FE request reaches the band, and every mode is checked.
  r = run_gearvib("compare " + kScenes + "n1_spur_pair.toml -q --json " + path("auto.json"));
  EXPECT_EQ(r.status, 0) << r.output;
  const auto a = nlohmann::json::parse(read(path("auto.json")));
  EXPECT_TRUE(a["not_checked"].empty());
  EXPECT_EQ(a["pairs"].size(), 9u);
  // A band narrower than the lumped spectrum lists the modes above it instead of judging them.
  r = run_gearvib("compare " + kScenes + "n1_spur_pair.toml --band 4000 -q --json " + path("band.json"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(read(path("band.json")))["outside_band"], nlohmann::json::array({14}));
}

TEST_F(FemCli, CompareGatesACiJobWithItsExitStatusAndWritesTheReport) {
  const std::string stiff = write("stiff.toml", pair_scene(2.06e15));
  auto r = run_gearvib("compare " + stiff + " -q --report " + path("report"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("PASS: 13 of 13 lumped modes"), std::string::npos) << r.output;
  for (const char* name : {"report.html", "report.md", "correlation.json", "pairs.csv", "mac.svg", "delta_f.svg", "comac.svg"})
    EXPECT_TRUE(fs::exists(path("report/") + name)) << name;
  const auto j = nlohmann::json::parse(read(path("report/correlation.json")));
  EXPECT_TRUE(j["pass"].get<bool>());
  ASSERT_FALSE(j["assumptions"].empty());
  EXPECT_EQ(j["assumptions"][0]["component"], "pinion1");
  // pairs.csv holds numbers: the delta f column parses as one.
  const std::string csv = read(path("report/pairs.csv"));
  EXPECT_EQ(csv.rfind("lumped_mode,f_lumped_hz,fe_mode,f_fe_hz,delta_f_percent,", 0), 0u) << csv;
  const std::string row = csv.substr(csv.find('\n') + 1);
  std::vector<std::string> cells;
  for (std::size_t at = 0, next; (next = row.find(',', at)) != std::string::npos && cells.size() < 5; at = next + 1)
    cells.push_back(row.substr(at, next - at));
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_LT(std::abs(std::stod(cells[4])), 3.0) << cells[4];
  EXPECT_NE(read(path("report/report.html")).find("<svg"), std::string::npos);

  // The calibrated stiffness round-trips through `gearvib modes`: the same frequencies.
  ASSERT_TRUE(fs::exists(path("report/calibrated_stiffness.toml")));
  const std::string calibrated = write("calibrated_scene.toml", pair_scene(2.06e15) + "[calibration]\nstiffness_file = \"report/calibrated_stiffness.toml\"\n");
  r = run_gearvib("modes " + calibrated + " -q --json " + path("calibrated_modes.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto modes = nlohmann::json::parse(read(path("calibrated_modes.json")));
  const auto& cal_pairs = j["calibrated"]["pairs"];
  ASSERT_FALSE(cal_pairs.empty());
  for (const auto& p : cal_pairs) {
    const double f = p["lumped_hz"].get<double>();
    const double g = modes["modes"][p["lumped_mode"].get<int>() - 1]["frequency_hz"].get<double>();
    EXPECT_NEAR(g, f, 1e-10 * f) << p["lumped_mode"];
  }
  EXPECT_TRUE(j["calibrated"]["pass"].get<bool>());

  // The FE gear made soft (E / 1e6, a rubber hub): only the FE side changes, and it fails.
  const std::string soft = write("soft.toml", pair_scene(2.06e9));
  r = run_gearvib("compare " + soft + " -q");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("PASS: "), std::string::npos) << r.output;

  r = run_gearvib("compare " + stiff + " --tolerance 2");
  EXPECT_EQ(r.status, 2) << r.output;
  r = run_gearvib("compare " + stiff + " --report " + stiff);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the report folder is a file"), std::string::npos) << r.output;
}


TEST_F(FemCli, ConvergenceExtrapolatesTowardsAFinerMeshAndPlacesTheLumpedModel) {
  const std::string scene = kScenes + "n1_spur_pair.toml";
  auto r = run_gearvib("convergence " + scene + " --sizes 0.02,0.014,0.01 --modes 4 -q --out " + path("conv"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* name : {"convergence.csv", "convergence.json", "convergence.md", "convergence.svg", "convergence_modes.svg"})
    EXPECT_TRUE(fs::exists(path("conv/") + name)) << name;
  EXPECT_NE(r.output.find("| lumped |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("## Numerical health"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read(path("conv/convergence.json")));
  ASSERT_EQ(j["runs"].size(), 6u);  // P1 and P2 at three sizes
  ASSERT_EQ(j["limits"].size(), 4u);
  for (int k = 0; k < 6; ++k) {
    const auto& run = j["runs"][k];
    EXPECT_EQ(run["order"].get<int>(), k < 3 ? 1 : 2);
    EXPECT_EQ(run["modes_without_partner"].get<int>(), 0);
    EXPECT_LT(run["max_residual"].get<double>(), 1e-8);
    EXPECT_EQ(run["rigid_body_modes"].get<int>(), run["expected_rigid_body_modes"].get<int>());
    EXPECT_TRUE(run["warnings"].empty());
    if (k % 3) {
      EXPECT_LT(run["representative_size_m"].get<double>(), j["runs"][k - 1]["representative_size_m"].get<double>());
    }
  }
  // The CSV: one row per run and mode, and one per lumped mode.
  const std::string csv = read(path("conv/convergence.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 6 * 4 + 4);

  // An independent finer P2 run (h = 7 mm, not in the ladder): the extrapolated limit of every
  // mode is closer to it than the ladder's finest run is.
  r = run_gearvib("fem " + scene + " --order 2 --element-size 0.007 -q --json " + path("fine.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto fine = nlohmann::json::parse(read(path("fine.json")));
  const int rigid = fine["rigid_body_modes"].get<int>();
  const auto& finest = j["runs"][5]["frequencies_hz"];
  for (int i = 0; i < 4; ++i) {
    const double f_fine = fine["frequencies_hz"][rigid + i].get<double>();
    const double limit = j["limits"][i]["limit_hz"].get<double>();
    EXPECT_LT(std::abs(limit - f_fine), std::abs(finest[i].get<double>() - f_fine)) << "mode " << i + 1;
    // The lumped model of this stiff-bodied pair is within 1 % of the limit, paired at MAC > 0.99.
    EXPECT_LT(std::abs(j["lumped"]["relative_errors"][i].get<double>()), 0.01) << "mode " << i + 1;
    EXPECT_GT(j["lumped"]["weighted_mac"][i].get<double>(), 0.99) << "mode " << i + 1;
  }

  // Bad input: exit 2 with one line naming what is wrong.
  r = run_gearvib("convergence " + scene + " --orders 3 -q --out " + path("conv"));
  EXPECT_EQ(r.status, 2) << r.output;
  r = run_gearvib("convergence " + scene + " --sizes 0.02,-1 -q --out " + path("conv"));
  EXPECT_EQ(r.status, 2) << r.output;
  r = run_gearvib("convergence " + scene + " -q --out " + path("fine.json"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the output folder is a file"), std::string::npos) << r.output;
  const std::string fixed = write("fixed.toml", read(scene) + "\n[fem]\nmesh_file = \"" + std::string(GEARVIB_SOURCE_DIR) +
                                                    "/meshes/n1_webbed_gear.msh\"\n");
  r = run_gearvib("convergence " + fixed + " -q --out " + path("conv"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("mesh_file"), std::string::npos) << r.output;
  r = run_gearvib("convergence " + path("missing.toml") + " -q --out " + path("conv"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("missing.toml"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace gearvib::test
