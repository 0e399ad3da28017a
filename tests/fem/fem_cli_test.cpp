// The FE commands as a user runs them: gearvib mesh and gearvib fem, their outputs and exit
// codes, and that the lumped program never links deal.II or Gmsh.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <cstring>
#include <map>
#include <regex>
#include <sstream>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <zlib.h>

#include "../apps/run_command.hpp"
#include "fem_test_support.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/mesh_data.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/fem/model.hpp"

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
  // Without --vtu no mode field is built on the mesh: the fit starts from the eigenvectors and
  // gives the same numbers, bit for bit (but the times and the memory).
  const auto again = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --order 1 --element-size 0.01 --modes 8 -q --json " + path("no_vtu.json"));
  ASSERT_EQ(again.status, 0) << again.output;
  auto with = j, without = nlohmann::json::parse(read(path("no_vtu.json")));
  for (auto* result : {&with, &without}) result->erase("stages"), result->erase("peak_rss_mb_per_rank");
  EXPECT_EQ(without, with);
}

TEST_F(FemCli, AMaterialOnlySceneSolvesTheFreeBodiesOfAMeshFile) {
  // -q: the mesh is written and nothing is said
  const auto meshed = run_gearvib("mesh " + kScenes + "n1_spur_pair.toml -o " + path("pair.msh") + " --element-size 0.015 -q");
  ASSERT_EQ(meshed.status, 0) << meshed.output;
  EXPECT_EQ(meshed.output, "");
  ASSERT_TRUE(fs::exists(path("pair.msh")));
  const std::string scene = write("steel.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n");
  const auto r = run_gearvib("fem " + scene + " --mesh " + path("pair.msh") + " --modes 6 --order 1 -q --json " + path("free.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(read(path("free.json")));
  EXPECT_EQ(j["rigid_body_modes"], 12);  // two free discs
  EXPECT_EQ(j["coordinates"].size(), 0u);
}

TEST_F(FemCli, AMeshOfLinearTetrahedraIsNotedAndTheShapesGoToParaViewAsASeries) {
  // gearvib mesh writes 4-node tetrahedra by default: it says that fem --mesh then solves P2 on
  // straight-sided cells, and fem says it again when it reads the file
  auto r = run_gearvib("mesh " + kScenes + "n1_spur_pair.toml -o " + path("linear.msh") + " --element-size 0.015");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("note: 4-node tetrahedra: 'gearvib fem --mesh " + path("linear.msh") + "' solves P2 on straight-sided cells"),
            std::string::npos)
      << r.output;
  r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --mesh " + path("linear.msh") + " --modes 3 --pvd " + path("n1.pvd"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("note: " + path("linear.msh") + " holds 4-node tetrahedra: P2 on straight-sided cells"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("gearvib fem: wrote " + path("n1.pvd") + " (and 3 .vtu files beside it)"), std::string::npos) << r.output;
  // the series: one file per flexible mode (6, 7, 8), the mode number as the time
  const std::string pvd = read(path("n1.pvd"));
  for (const char* mode : {"06", "07", "08"}) {
    EXPECT_NE(pvd.find(std::string("file=\"n1_mode_") + mode + ".vtu\""), std::string::npos) << pvd;
    const std::string vtu = read(path(std::string("n1_mode_") + mode + ".vtu"));
    EXPECT_NE(vtu.find("Name=\"displacement\""), std::string::npos);
    EXPECT_NE(vtu.find("Name=\"frequency_hz\" NumberOfTuples=\"1\""), std::string::npos);
  }
  EXPECT_NE(pvd.find("<DataSet timestep=\"6\""), std::string::npos) << pvd;
  EXPECT_FALSE(fs::exists(path("n1_mode_05.vtu")));
  // a series is a .pvd file, refused before the solve otherwise
  r = run_gearvib("fem " + kScenes + "n1_spur_pair.toml --mesh " + path("linear.msh") + " --pvd " + path("n1.vtu") + " -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "gearvib: error: " + path("n1.vtu") + ": a mode series is a .pvd file (its .vtu files are written beside it)\n");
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
  // FROM:TO leaves out the modes below FROM as well, and says so
  r = run_gearvib("compare " + kScenes + "n1_spur_pair.toml --band 100:4000 --json " + path("range.json"));
  EXPECT_EQ(r.status, 0) << r.output;
  const auto range = nlohmann::json::parse(read(path("range.json")));
  EXPECT_EQ(range["outside_band"], nlohmann::json::array({6, 14}));
  EXPECT_EQ(range["band_min_hz"], 100.0);
  EXPECT_NE(r.output.find("outside the band (100 to 4000 Hz), not judged: lumped modes 6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lumped modes from 100 up to 4000 Hz paired"), std::string::npos) << r.output;
}

TEST_F(FemCli, CompareGatesACiJobWithItsExitStatusAndWritesTheReport) {
  const std::string stiff = write("stiff.toml", pair_scene(2.06e15));
  auto r = run_gearvib("compare " + stiff + " --report " + path("report"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("PASS: 13 of 13 lumped modes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gearvib compare: wrote " + path("report") + "/report.html"), std::string::npos) << r.output;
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
  const std::string html = read(path("report/report.html"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  // a passing report marks where the models differ in amber, and nothing in red
  EXPECT_NE(html.find("<tr class=\"note\"><td>pinion1</td>"), std::string::npos);
  EXPECT_EQ(html.find("class=\"bad\""), std::string::npos);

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
  r = run_gearvib("compare " + soft);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("PASS: "), std::string::npos) << r.output;
  // its sentences name the FE bodies as the lumped model does (gear1, not the mesh group gear_1)
  EXPECT_NE(r.output.find("gear1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("gear_1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("pinion_1"), std::string::npos) << r.output;
  // -q: the verdict is the exit status alone; nothing but errors and warnings is printed
  r = run_gearvib("compare " + soft + " -q");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(r.output.find("FAIL: "), std::string::npos) << r.output;

  r = run_gearvib("compare " + stiff + " --tolerance 2");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("gearvib: error: --tolerance: 2: must lie in (0, 1): a fraction of f_FE"), std::string::npos) << r.output;
  // --band takes a range, as sweep's does; a single value stays the upper limit
  r = run_gearvib("compare " + stiff + " --band 3000:1000");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("gearvib: error: --band: 3000:1000: need 0 <= FROM < TO (Hz)"), std::string::npos) << r.output;
  r = run_gearvib("compare " + stiff + " --modes 0");
  EXPECT_NE(r.output.find("gearvib: error: --modes: 0: must lie in 1..2000\nRun 'gearvib compare --help' for usage."),
            std::string::npos)
      << r.output;
  r = run_gearvib("compare " + stiff + " --report " + stiff);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the report folder is a file"), std::string::npos) << r.output;
}


TEST_F(FemCli, ConvergenceExtrapolatesTowardsAFinerMeshAndPlacesTheLumpedModel) {
  const std::string scene = kScenes + "n1_spur_pair.toml";
  // straight-sided cells, whose frequencies converge smoothly as h² (the geometry's faceting):
  // the extrapolation's own test (curved cells converge faster, to a singularity-limited rate,
  // CurvedMesh.*)
  auto r = run_gearvib("convergence " + scene + " --geometry straight --sizes 0.02,0.014,0.01 --modes 4 -q --out " + path("conv"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* name : {"convergence.csv", "convergence.json", "convergence.md", "convergence.svg", "convergence_modes.svg"})
    EXPECT_TRUE(fs::exists(path("conv/") + name)) << name;
  EXPECT_EQ(r.output.find("| lumped |"), std::string::npos) << r.output;  // -q: the report is in the folder only
  const std::string md = read(path("conv/convergence.md"));
  EXPECT_NE(md.find("| lumped |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Numerical health"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(read(path("conv/convergence.json")));
  // measured modes are numbered as gearvib modes numbers them: n = 1's first flexible mode is 6
  EXPECT_EQ(j["limits"][0]["mode"], 6);
  EXPECT_EQ(j["limits"][0]["flexible_mode"], 1);
  EXPECT_NE(md.find("(modes 6 to 9, numbered with the 5 rigid-body modes counted"), std::string::npos) << md;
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
  r = run_gearvib("fem " + scene + " --order 2 --geometry straight --element-size 0.007 -q --json " + path("fine.json"));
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

  // A size above the scene's thinnest part (20 mm here) runs, with a warning in the output and the report.
  r = run_gearvib("convergence " + scene + " --sizes 0.05 --orders 1 --modes 2 -q --out " + path("coarse"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gearvib convergence: warning: element sizes 50 mm exceed the thinnest part of the scene (20 mm)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(read(path("coarse/convergence.md")).find("- warning: element sizes 50 mm exceed"), std::string::npos);
  EXPECT_EQ(md.find("exceed the thinnest part"), std::string::npos);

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


namespace hostile {

/// A mesh as MSH 2.2 text: nodes tagged 1.., tetrahedra with their group's index + 1 as
/// physical tag; `node_line` may rewrite each node's line (its 0-based index and text).
std::string msh22(const fem::MeshData& mesh, const std::function<std::string(int, const std::string&)>& node_line = {}) {
  std::ostringstream out;
  out.precision(17);
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n" << mesh.groups.size() << "\n";
  for (std::size_t g = 0; g < mesh.groups.size(); ++g) out << "3 " << g + 1 << " \"" << mesh.groups[g].name << "\"\n";
  out << "$EndPhysicalNames\n$Nodes\n" << mesh.n_nodes() << "\n";
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    std::ostringstream line;
    line.precision(17);
    const auto& x = mesh.nodes[static_cast<std::size_t>(n)];
    line << n + 1 << " " << x.x() << " " << x.y() << " " << x.z();
    out << (node_line ? node_line(n, line.str()) : line.str()) << "\n";
  }
  out << "$EndNodes\n$Elements\n" << mesh.n_cells() << "\n";
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int tag = mesh.cell_group[static_cast<std::size_t>(c)] + 1;
    out << c + 1 << " 4 2 " << tag << " " << tag;
    for (int v : mesh.cells[static_cast<std::size_t>(c)]) out << " " << v + 1;
    out << "\n";
  }
  out << "$EndElements\n";
  return out.str();
}

/// The cells of group `name` again, on copies of their nodes moved by `shift`.
fem::MeshData with_copy_of(fem::MeshData mesh, const std::string& name, const Eigen::Vector3d& shift, bool replace) {
  const int g = mesh.group_index(name);
  std::vector<int> copy(mesh.nodes.size(), -1);
  const int n_cells = mesh.n_cells();
  for (int c = 0; c < n_cells; ++c) {
    if (mesh.cell_group[static_cast<std::size_t>(c)] != g) continue;
    std::array<int, 4> cell = mesh.cells[static_cast<std::size_t>(c)];
    for (int& n : cell) {
      if (copy[static_cast<std::size_t>(n)] < 0) {
        copy[static_cast<std::size_t>(n)] = mesh.n_nodes();
        mesh.nodes.push_back(mesh.nodes[static_cast<std::size_t>(n)] + shift);
      }
      n = copy[static_cast<std::size_t>(n)];
    }
    if (replace) {
      mesh.cells[static_cast<std::size_t>(c)] = cell;
    } else {
      mesh.cells.push_back(cell);
      mesh.cell_group.push_back(g);
    }
  }
  return mesh;
}

}  // namespace hostile

// Hostile mesh files through the command line (docs/stability.md): each gives exit 2 within 10 s and one
// line that names the file (and its line, where the reader finds it), or is read as documented.
TEST_F(FemCli, HostileMeshFilesExitTwoWithOneLineNamingTheFile) {
  const std::string n1 = kScenes + "n1_spur_pair.toml", n2 = kScenes + "n2_dual_mesh.toml";
  const auto generated = [&](const std::string& scene_path, double h) {
    std::ifstream in(scene_path);
    std::stringstream text;
    text << in.rdbuf();
    lumped::Scene scene = io::parse_scene(text.str(), scene_path);
    scene.fem.element_size = h;
    return fem::scene_mesh(scene, scene_path);
  };
  const fem::MeshData mesh = generated(n1, 0.01);
  const std::string valid = hostile::msh22(mesh);
  struct Case {
    std::string name, text, scene, expect;
    int status = 2;
  };
  const auto node_text = [&](int which, const std::string& replacement) {
    return hostile::msh22(mesh, [&](int n, const std::string& line) {
      return n == which ? std::to_string(n + 1) + " " + replacement : line;
    });
  };
  std::string crlf;
  for (char c : valid) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  fem::MeshData mm = mesh;
  for (auto& x : mm.nodes) x *= 1000.0;
  fem::MeshData sliver = mesh;
  sliver.nodes.push_back(mesh.nodes[0] + Eigen::Vector3d(1e-3, 0, 0));
  sliver.nodes.push_back(mesh.nodes[0] + Eigen::Vector3d(2e-3, 0, 0));
  sliver.nodes.push_back(mesh.nodes[0] + Eigen::Vector3d(3e-3, 0, 0));
  sliver.cells.push_back({{0, sliver.n_nodes() - 3, sliver.n_nodes() - 2, sliver.n_nodes() - 1}});
  sliver.cell_group.push_back(0);
  // the gear moved onto the pinion's axis: two bodies that overlap
  fem::MeshData overlap = hostile::with_copy_of(mesh, "gear_1", Eigen::Vector3d(0, -0.1125, 0), true);
  const fem::MeshData n2_mesh = generated(n2, 0.02);
  std::string stale_scene = read(n1);
  // both radii grown alike (module 3.33 mm): a scene that meshes, and not the one of the file
  stale_scene.replace(stale_scene.find("pitch_radius = 0.045"), 20, "pitch_radius = 0.050");
  stale_scene.replace(stale_scene.find("pitch_radius = 0.0675"), 21, "pitch_radius = 0.0750");
  const std::string stale = write("stale.toml", stale_scene);
  std::vector<Case> cases = {
      {"nan.msh", node_text(5, "nan 0 0"), n1, ":16: a node coordinate = 'nan': must be a finite number"},
      {"inf.msh", node_text(5, "0 inf 0"), n1, ": must be a finite number"},
      {"huge.msh", node_text(5, "1e300 0 0"), n1, ":16: a node coordinate = 1e+300: beyond 1e6 m from the origin"},
      {"tag.msh", "", n1, "an element refers to node 6, which $Nodes does not define"},
      {"duplicate.msh", "", n1, ""},
      {"sliver.msh", hostile::msh22(sliver), n1, "degenerate tetrahedra"},
      {"pieces.msh", hostile::msh22(hostile::with_copy_of(mesh, "pinion_1", Eigen::Vector3d::Zero(), false)), n1,
       "physical volume 'pinion_1' is 2 pieces that share no node"},
      {"overlap.msh", hostile::msh22(overlap), n1, "physical volume 'gear_1'"},
      {"count.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2000000000\n1 0 0 0\n", n1, ":5: the number of nodes = 2000000000: out of range"},
      {"crlf.msh", crlf, n1, "", 0},
      {"mm.msh", hostile::msh22(mm), n1, "the mesh looks like millimetres"},
      {"stale.msh", valid, stale, "reaches 0.045 m from its axis, where the scene"},
      {"apart.msh", hostile::msh22(hostile::with_copy_of(n2_mesh, "gear_1", Eigen::Vector3d::Zero(), true)), n2,
       "physical volume 'gear_1' shares 0 nodes with 'countershaft_1', its counter-shaft"},
  };
  // a duplicated node tag: node 6 written a second time in place of node 7
  cases[4].text = hostile::msh22(mesh, [&](int n, const std::string& line) {
    if (n != 6) return line;
    std::ostringstream six;
    six.precision(17);
    six << "6 " << mesh.nodes[5].x() << " " << mesh.nodes[5].y() << " " << mesh.nodes[5].z();
    return six.str();
  });
  cases[4].expect = "node 6 is defined twice";
  // node 6 tagged 2^31 instead: read (tags are 64-bit), so node 6 is missing where a cell uses it
  cases[3].text = hostile::msh22(mesh, [&](int n, const std::string& line) {
    return n == 5 ? "2147483648" + line.substr(line.find(' ')) : line;
  });
  for (const Case& c : cases) {
    const std::string file = write(c.name, c.text);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_gearvib("fem " + c.scene + " --mesh " + file + " -q --modes 3");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.output;
    if (c.status != 2) continue;  // a file that is read is then solved: its time is the solve's
    EXPECT_LT(seconds, 10.0) << c.name;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.name << ": " << r.output;
    EXPECT_EQ(r.output.rfind("gearvib: error: " + file, 0), 0u) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
  }
}

}  // namespace
}  // namespace gearvib::test

namespace gearvib::test {
namespace {

/// For the sanitizer build: OpenMPI's runtime keeps allocations past MPI_Finalize, which
/// scripts/lsan.supp suppresses by its libraries' names; the fast unwinder stops inside them
/// without naming them, so the processes that start MPI unwind fully (ignored without ASan).
std::string mpi_leak_stacks() { return "env ASAN_OPTIONS=\"${ASAN_OPTIONS}:fast_unwind_on_malloc=0\" "; }

/// `mpirun -np K` before a command (OpenMPI's; it must be allowed to run as root on CI). The
/// MPI variables of this process are dropped first: after an in-process SLEPc test this process
/// is an MPI singleton, and mpirun refuses to start inside one. OpenMPI's component settings
/// (OMPI_MCA_mca_base_*, which the sanitizer job sets) are kept.
std::string mpirun(int ranks) {
  return std::string("for v in $(env | grep -v '^OMPI_MCA_mca_base_' | sed -n 's/^\\(OMPI_[^=]*\\|PMIX_[^=]*\\|OPAL_[^=]*\\)=.*/\\1/p'); do unset $v; done; "
                     "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 120 ") +
         GEARVIB_MPIEXEC + " --oversubscribe -np " + std::to_string(ranks) + " " + mpi_leak_stacks();
}

/// MPI runs of the FE programs (gearvib/fem/mpi.hpp), through mpirun.
class FemMpi : public FemCli {
 protected:
  /// n = 1 meshed coarsely (a few thousand coordinates): its path.
  std::string coarse_n1_mesh() const {
    const auto r = run_gearvib("mesh " + kScenes + "n1_spur_pair.toml --element-size 0.03 -o " + path("coarse.msh"));
    EXPECT_EQ(r.status, 0) << r.output;
    return path("coarse.msh");
  }
  /// `gearvib fem RUN -q` on one process and on `ranks` MPI ranks: their JSON results.
  std::pair<nlohmann::json, nlohmann::json> one_and_on_ranks(const std::string& run, int ranks) const {
    const std::string fem = std::string(GEARVIB_EXECUTABLE) + " fem " + run + " -q --json ";
    auto r = run_command(mpi_leak_stacks() + fem + path("one.json"));
    EXPECT_EQ(r.status, 0) << r.output;
    r = run_command(mpirun(ranks) + fem + path("ranks.json"));
    EXPECT_EQ(r.status, 0) << r.output;
    return {nlohmann::json::parse(read(path("one.json"))), nlohmann::json::parse(read(path("ranks.json")))};
  }
};

/// Frequencies to 1e-8 relative, fitted shapes to MAC > 0.999999 (the "identical" of
/// docs/scale.md), and each flexible mode's energy shares, which the ranks' fit sums over their
/// own cells, to 1e-6 (they agreed to 1e-11 on n = 1; a cell missed or counted twice moves them
/// by far more: the subdomains' interface alone is 7 % of the cells). Not the body rigidities:
/// a ratio of two energies, they follow the two eigensolvers' shapes: 2e-6 apart on n = 1 on an
/// idle machine, as they were with the fit on rank 0, and up to 4e-4 on a loaded one.
void expect_identical(const nlohmann::json& one, const nlohmann::json& two) {
  ASSERT_EQ(one["frequencies_hz"].size(), two["frequencies_hz"].size());
  ASSERT_EQ(one["rigid_body_modes"], two["rigid_body_modes"]);
  const std::size_t rigid = one["rigid_body_modes"].get<std::size_t>();
  for (std::size_t j = rigid; j < one["frequencies_hz"].size(); ++j) {
    const double a = one["frequencies_hz"][j].get<double>(), b = two["frequencies_hz"][j].get<double>();
    EXPECT_NEAR(b, a, 1e-8 * a) << "mode " << j + 1;
    auto u = one["fitted_shapes"][j].get<std::vector<double>>(), v = two["fitted_shapes"][j].get<std::vector<double>>();
    ASSERT_EQ(u.size(), v.size());
    if (!u.empty()) {  // free bodies have no fitted coordinates
      const Eigen::Map<Eigen::VectorXd> a(u.data(), static_cast<Eigen::Index>(u.size())), b(v.data(), static_cast<Eigen::Index>(v.size()));
      EXPECT_GT(compare::mac(a, b)(0, 0), 0.999999) << "mode " << j + 1;
    }
    const auto x = one["energy_share"][j].get<std::vector<double>>(), y = two["energy_share"][j].get<std::vector<double>>();
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(y[k], x[k], 1e-6) << "energy share of mode " << j + 1 << ", body " << k;
  }
}

/// Every process's peak memory, in rank order: one entry per MPI rank (one on one process).
void expect_peaks(const nlohmann::json& result, std::size_t processes) {
  const auto peaks = result["peak_rss_mb_per_rank"].get<std::vector<double>>();
  EXPECT_EQ(peaks.size(), processes) << result["peak_rss_mb_per_rank"];
  for (const double mb : peaks) EXPECT_GT(mb, 10.0) << result["peak_rss_mb_per_rank"];
}

TEST_F(FemMpi, TwoAndThreeRanksGiveTheModesOfOneOnTheSpurPairAndOnAUserMeshOfFreeBodies) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string n1 = kScenes + "n1_spur_pair.toml";
  auto r = run_gearvib("mesh " + n1 + " -o " + path("n1.msh"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string free = write("free.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n"
                                              "[fem]\nmodes = 12\n");
  // the scene (its bodies on reference nodes, rigid modes found), and the same mesh as a user's
  // mesh of two free bodies (12 rigid modes deflated, distributed as vectors over the ranks)
  bool unequal_blocks = false;
  // The rows follow METIS subdomains (model.cpp, partition()): on this mesh a rank's rows stay
  // within 10 % of an even share. The cells integrated on two or more ranks were 242 and 425 of
  // 3,468 for the free bodies on 2 and 3 ranks, 238 and 315 for the scene, whose tied cells
  // reach the last rank's reference rows through merge_reference_rows(); the most cells on a
  // rank were within 1.25 times the fewest. The split by rows of the serial numbering gave 1,768,
  // 1,798, 2,257 and 2,398 cells on two or more ranks; METIS with every tied cell integrated
  // again on the last rank gave 820 and 1,315 for the scene, and 2,594 cells against 1,694.
  const auto expect_split = [](const nlohmann::json& result, double most_shared) {
    const auto rows = result["rows_per_rank"].get<std::vector<int>>();
    const auto cells = result["cells_per_rank"].get<std::vector<long long>>();
    ASSERT_EQ(rows.size(), result["ranks"].get<std::size_t>());
    ASSERT_EQ(cells.size(), rows.size());
    EXPECT_EQ(std::accumulate(rows.begin(), rows.end(), 0), result["dofs"].get<int>());
    const double share = result["dofs"].get<double>() / static_cast<double>(rows.size());
    for (const int r : rows) EXPECT_NEAR(r, share, 0.15 * share) << result["rows_per_rank"];
    const auto shared = result["cells_on_two_or_more_ranks"].get<long long>();
    EXPECT_GE(std::accumulate(cells.begin(), cells.end(), 0LL) - shared, result["cells"].get<long long>());
    EXPECT_LT(static_cast<double>(shared), most_shared * result["cells"].get<double>()) << result["cells_per_rank"];
    EXPECT_LT(static_cast<double>(*std::max_element(cells.begin(), cells.end())),
              1.35 * static_cast<double>(*std::min_element(cells.begin(), cells.end())))
        << result["cells_per_rank"];
  };
  for (const std::string& run : {n1 + " --mesh " + path("n1.msh"), free + " --mesh " + path("n1.msh")}) {
    r = run_gearvib("fem " + run + " -q --eigensolver block --json " + path("block.json"));
    ASSERT_EQ(r.status, 0) << r.output;
    r = run_command(mpi_leak_stacks() + GEARVIB_EXECUTABLE + " fem " + run + " -q --eigensolver slepc --json " + path("one.json"));
    ASSERT_EQ(r.status, 0) << r.output;
    // two ranks: the default there, SLEPc's Krylov-Schur, and the block Lanczos on MUMPS's factor
    r = run_command(mpirun(2) + GEARVIB_EXECUTABLE + " fem " + run + " -q --json " + path("two.json"));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output, "") << "rank 0 writes the outputs, the other ranks nothing";
    r = run_command(mpirun(2) + GEARVIB_EXECUTABLE + " fem " + run + " -q --eigensolver block --json " + path("two_block.json"));
    ASSERT_EQ(r.status, 0) << r.output;
    // three ranks: blocks of rows of unequal size where the solved coordinates are not a
    // multiple of 3 (the scene's, with its reference coordinates; the free bodies' are)
    r = run_command(mpirun(3) + GEARVIB_EXECUTABLE + " fem " + run + " -q --json " + path("three.json"));
    ASSERT_EQ(r.status, 0) << r.output;
    const auto three = nlohmann::json::parse(read(path("three.json")));
    EXPECT_EQ(three["ranks"], 3);
    unequal_blocks = unequal_blocks || three["dofs"].get<int>() % 3 != 0;
    const auto block = nlohmann::json::parse(read(path("block.json")));
    const auto one = nlohmann::json::parse(read(path("one.json")));
    const auto two = nlohmann::json::parse(read(path("two.json")));
    const auto two_block = nlohmann::json::parse(read(path("two_block.json")));
    EXPECT_EQ(one["ranks"], 1);
    EXPECT_EQ(two["ranks"], 2);
    EXPECT_EQ(two_block["ranks"], 2);
    expect_peaks(one, 1);
    expect_peaks(two, 2);
    expect_peaks(three, 3);
    // the serial default's iteration (the block Lanczos, or Spectra's after it) on the other factor
    std::string block_on_mumps = block["solver"].get<std::string>();
    const std::string cholmod = "CHOLMOD supernodal Cholesky";
    ASSERT_NE(block_on_mumps.find(cholmod), std::string::npos) << block_on_mumps;
    block_on_mumps.replace(block_on_mumps.find(cholmod), cholmod.size(), "MUMPS Cholesky (PETSc 3.18.5) on 2 MPI ranks");
    EXPECT_EQ(two_block["solver"], block_on_mumps);
    EXPECT_NE(two["solver"].get<std::string>().find("Krylov-Schur shift-invert + MUMPS Cholesky (PETSc 3.18.5) on 2 MPI ranks"),
              std::string::npos)
        << two["solver"];
    // the fill of the two orderings of one matrix (CHOLMOD's METIS, MUMPS's PORD): the same order
    const double cholmod_fill = block["factor_entries"].get<double>(), mumps_fill = two["factor_entries"].get<double>();
    EXPECT_GT(cholmod_fill, 0.0);
    EXPECT_GT(mumps_fill, 0.0);
    EXPECT_LT(std::max(cholmod_fill, mumps_fill) / std::min(cholmod_fill, mumps_fill), 3.0) << cholmod_fill << " " << mumps_fill;
    const double most_shared = run.rfind(n1, 0) == 0 ? 0.15 : 0.2;
    expect_split(two, most_shared);
    expect_split(three, most_shared);
    for (const auto* ranks_run : {&two, &two_block, &three}) {
      EXPECT_EQ((*ranks_run)["status"], "success") << (*ranks_run)["message"];
      expect_identical(one, *ranks_run);
      expect_identical(block, *ranks_run);
    }
  }
  EXPECT_TRUE(unequal_blocks) << "no run split its rows unequally";
}

/// A model of a few thousand coordinates with most of its modes asked for is solved whole by the
/// dense solver. Under mpirun the ranks assemble K and M and rank 0 gathers them for it: the
/// same modes as one process, which assembles them itself.
/// The binary arrays of a VTU as deal.II writes them (vtkZLibDataCompressor, UInt32 header): each
/// array's name ("points" for the points) and its numbers. Base64 and zlib decoded here, not by
/// gearvib's code: the header (block count, sizes, compressed sizes) is one base64 run, the
/// compressed blocks the next.
std::map<std::string, std::vector<double>> vtu_arrays(const std::string& text) {
  const auto base64 = [](const std::string& in) {
    std::string out;
    int bits = 0;
    std::uint32_t value = 0;  // the bits not yet taken: at most 14, kept below 2^24
    for (const char c : in) {
      const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
      const char* at = std::strchr(table, c);
      if (c == '=' || !at || c == '\0') continue;
      value = ((value << 6) | static_cast<std::uint32_t>(at - table)) & 0xffffffu, bits += 6;
      if (bits >= 8) bits -= 8, out.push_back(static_cast<char>((value >> bits) & 0xff));
    }
    return out;
  };
  std::map<std::string, std::vector<double>> arrays;
  const std::regex array("<DataArray type=\"(\\w+)\"(?: Name=\"(\\w+)\")?[^>]* format=\"binary\">\\s*(\\S+)\\s*</DataArray>");
  for (std::sregex_iterator m(text.begin(), text.end(), array), end; m != end; ++m) {
    const std::string type = (*m)[1], name = (*m)[2].matched ? std::string((*m)[2]) : "points", data = (*m)[3];
    std::uint32_t blocks = 0;
    std::memcpy(&blocks, base64(data.substr(0, 8)).data(), 4);
    const std::size_t header_chars = 4 * ((4 * (3 + blocks) + 2) / 3);
    const std::string header = base64(data.substr(0, header_chars)), packed = base64(data.substr(header_chars));
    std::vector<std::uint32_t> sizes(3 + blocks);
    std::memcpy(sizes.data(), header.data(), 4 * sizes.size());
    std::string raw;
    std::size_t at = 0;
    for (std::uint32_t b = 0; b < blocks; ++b) {
      std::string block(b + 1 < blocks ? sizes[1] : sizes[2], '\0');
      uLongf length = block.size();
      EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(block.data()), &length, reinterpret_cast<const Bytef*>(packed.data() + at), sizes[3 + b]), Z_OK);
      raw += block.substr(0, length);
      at += sizes[3 + b];
    }
    std::vector<double>& out = arrays[name];
    if (type == "Float32") {
      std::vector<float> v(raw.size() / 4);
      std::memcpy(v.data(), raw.data(), 4 * v.size());
      out.assign(v.begin(), v.end());
    }
  }
  return arrays;
}

/// Each point of the VTU files `texts` with the values of every mode_NN there and its body: a
/// point shared by cells, or by two pieces, once.
std::map<std::array<double, 3>, std::vector<double>> point_values(const std::vector<std::string>& texts, std::size_t& cells) {
  std::map<std::array<double, 3>, std::vector<double>> out;
  cells = 0;
  for (const std::string& text : texts) {
    const auto at = text.find("NumberOfCells=\"");
    if (at != std::string::npos) cells += std::stoul(text.substr(at + 15));
    auto a = vtu_arrays(text);
    const std::vector<double>& x = a["points"];
    for (std::size_t i = 0; 3 * i + 2 < x.size(); ++i) {
      std::vector<double> values;
      for (const auto& [name, v] : a)
        if (name.rfind("mode_", 0) == 0) values.insert(values.end(), v.begin() + 3 * i, v.begin() + 3 * i + 3);
      values.push_back(a["body"].at(i));
      out[{{x[3 * i], x[3 * i + 1], x[3 * i + 2]}}] = values;
    }
  }
  return out;
}

/// --vtu FILE.pvtu: under mpirun each rank writes its cells of the fit as its piece, with the mode
/// fields of the ranks' kept modes, and no rank gathers them. The pieces hold every cell once and,
/// point by point, the modes of one file of the whole mesh that rank 0 writes from the gathered
/// modes of another two-rank solve: each mode within the span of that file's modes of its
/// frequency (the rigid ones together; two runs of SLEPc on a loaded machine can turn a repeated
/// eigenspace's basis), to the VTU's single precision. A rank without cells writes no piece; a
/// piece's path that cannot be written stops the run before the solve.
TEST_F(FemMpi, AModeFieldPvtuHasOnePiecePerRankWithTheValuesOfTheWholeFile) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string fem = std::string(GEARVIB_EXECUTABLE) + " fem " + kScenes + "n1_spur_pair.toml --mesh " + coarse_n1_mesh() + " -q --vtu ";
  auto r = run_command(mpirun(2) + fem + path("whole.vtu") + " --json " + path("whole.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_command(mpirun(2) + fem + path("pieces.pvtu") + " --json " + path("pieces.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string record = read(path("pieces.pvtu"));
  EXPECT_NE(record.find("<Piece Source=\"pieces_0.vtu\"/>\n<Piece Source=\"pieces_1.vtu\"/>"), std::string::npos) << record;
  EXPECT_NE(record.find("Name=\"mode_01\" NumberOfComponents=\"3\""), std::string::npos) << record;
  std::size_t whole_cells = 0, piece_cells = 0;
  const auto whole = point_values({read(path("whole.vtu"))}, whole_cells);
  const auto pieces = point_values({read(path("pieces_0.vtu")), read(path("pieces_1.vtu"))}, piece_cells);
  EXPECT_GT(whole_cells, 100u);
  EXPECT_EQ(piece_cells, whole_cells);
  ASSERT_EQ(pieces.size(), whole.size());
  const auto f = nlohmann::json::parse(read(path("whole.json")))["frequencies_hz"].get<std::vector<double>>();
  const auto g = nlohmann::json::parse(read(path("pieces.json")))["frequencies_hz"].get<std::vector<double>>();
  ASSERT_EQ(g.size(), f.size());
  const auto modes = static_cast<Eigen::Index>(f.size()), points = static_cast<Eigen::Index>(whole.size());
  ASSERT_EQ(whole.begin()->second.size(), static_cast<std::size_t>(3 * modes + 1));
  Eigen::MatrixXd a(3 * points, modes), b(3 * points, modes);  // the displacements of each mode, point by point
  Eigen::Index p = 0;
  for (const auto& [x, values] : whole) {
    const auto other = pieces.find(x);
    ASSERT_NE(other, pieces.end());
    ASSERT_EQ(other->second.size(), values.size());
    EXPECT_EQ(other->second.back(), values.back()) << "body";
    for (Eigen::Index j = 0; j < modes; ++j)
      for (int c = 0; c < 3; ++c) a(3 * p + c, j) = values[3 * j + c], b(3 * p + c, j) = other->second[3 * j + c];
    ++p;
  }
  for (Eigen::Index j = 0; j < modes; ++j) {
    EXPECT_NEAR(g[j], f[j], 1e-8 * f[j]) << "mode " << j + 1;
    std::vector<Eigen::Index> same;  // the whole file's modes of mode j's frequency
    for (Eigen::Index i = 0; i < modes; ++i)
      if (std::abs(f[i] - f[j]) <= 1e-6 * f[j]) same.push_back(i);
    Eigen::MatrixXd span(3 * points, static_cast<Eigen::Index>(same.size()));
    for (std::size_t k = 0; k < same.size(); ++k) span.col(static_cast<Eigen::Index>(k)) = a.col(same[k]);
    const Eigen::VectorXd left = b.col(j) - span * span.colPivHouseholderQr().solve(b.col(j));
    EXPECT_GT(b.col(j).norm(), 1.0) << "mode " << j + 1;
    EXPECT_LE(left.norm(), 1e-5 * b.col(j).norm()) << "mode " << j + 1 << " outside the span of " << same.size() << " modes";
  }
  // On one process the whole mesh is the one piece.
  r = run_command(mpi_leak_stacks() + fem + path("one.pvtu"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(read(path("one.pvtu")).find("<Piece Source=\"one_0.vtu\"/>\n</PUnstructuredGrid>"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("one_1.vtu")));
  // Three ranks on a mesh of two cells: a rank that counts no cell (each cell counts on the first
  // rank whose rows it touches) writes no piece and is not listed.
  const std::string two_cells = write("two_cells.msh",
                                      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"block\"\n$EndPhysicalNames\n"
                                      "$Nodes\n5\n1 0 0 0\n2 0.1 0 0\n3 0 0.1 0\n4 0 0 0.1\n5 0.1 0.1 0.1\n$EndNodes\n"
                                      "$Elements\n2\n1 4 2 1 1 1 2 3 4\n2 4 2 1 1 2 3 4 5\n$EndElements\n");
  const std::string steel = write("steel.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n");
  r = run_command(mpirun(3) + GEARVIB_EXECUTABLE + " fem " + steel + " --mesh " + two_cells + " --order 1 --modes 3 -q --vtu " +
                  path("two.pvtu"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string listing = read(path("two.pvtu"));
  int written = 0;
  for (int rank = 0; rank < 3; ++rank) {
    const std::string piece = "two_" + std::to_string(rank) + ".vtu";
    const bool listed = listing.find("<Piece Source=\"" + piece + "\"/>") != std::string::npos;
    EXPECT_EQ(listed, fs::exists(path(piece))) << piece << "\n" << listing;
    written += listed;
  }
  EXPECT_GE(written, 1) << listing;
  EXPECT_LT(written, 3) << listing;
  // A piece that is a folder: the error names it, before any solve.
  fs::create_directory(path("bad_1.vtu"));
  r = run_command(mpirun(2) + fem + path("bad.pvtu"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(path("bad_1.vtu")), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("bad.pvtu")));
}

TEST_F(FemMpi, ASmallModelAssembledOnTheRanksIsGatheredWholeForTheDenseSolve) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const auto [one, two] = one_and_on_ranks(kScenes + "n1_spur_pair.toml --mesh " + coarse_n1_mesh() + " --order 1 --modes 400", 2);
  for (const auto* result : {&one, &two}) {
    EXPECT_NE((*result)["solver"].get<std::string>().find("dense"), std::string::npos) << (*result)["solver"];
    EXPECT_EQ((*result)["status"], "success") << (*result)["message"];
  }
  EXPECT_EQ(two["ranks"], 1) << "the dense solve runs on rank 0 alone";
  EXPECT_EQ(one["dofs"], two["dofs"]);
  expect_identical(one, two);
}

/// Gears tied whole to their reference nodes leave only the 14 reference and extra coordinates,
/// all on the last rank: the other ranks own no rows, each rank assembles its own cells (all of
/// their coordinates tied: their masses and their entries among the reference coordinates, which
/// reach the last rank), each cell on one rank, and the run is that of one process.
TEST_F(FemMpi, RanksWithoutRowsAssembleTheirOwnTiedCellsAndTheModesAreThoseOfOne) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string scene = write("body.toml", read(kScenes + "n1_spur_pair.toml") + "\n[fem]\ncoupling_surface = \"body\"\nmodes = 10\n");
  const auto [one, three] = one_and_on_ranks(scene + " --mesh " + coarse_n1_mesh(), 3);
  EXPECT_EQ(three["status"], "success") << three["message"];
  EXPECT_EQ(one["dofs"], 14);
  EXPECT_EQ(three["rows_per_rank"], nlohmann::json::parse("[0, 0, 14]"));
  long long cells = 0;
  for (int rank = 0; rank < 3; ++rank) {
    EXPECT_GT(three["cells_per_rank"][rank].get<long long>(), 0) << rank;
    cells += three["cells_per_rank"][rank].get<long long>();
  }
  EXPECT_EQ(cells, three["cells"].get<long long>());
  EXPECT_EQ(three["cells_on_two_or_more_ranks"], 0);
  expect_identical(one, three);
}

/// compare condenses the FE stiffness onto the lumped coordinates and calibrates the lumped model
/// on it: under mpirun those products run on the ranks' rows of K, which rank 0 no longer holds.
/// Its verdict, FE frequencies, stiffness table and calibrated model are those of one process
/// (CHOLMOD and the block Lanczos there; MUMPS and Krylov-Schur on two ranks). The calibration's
/// own refinement stops near 1e-7 (its `refinement_residual`), so its numbers are held to 1e-6.
TEST_F(FemMpi, CompareOnTwoRanksGivesTheVerdictStiffnessAndCalibratedModelOfOne) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string compare = std::string(GEARVIB_EXECUTABLE) + " compare " + kScenes + "n1_spur_pair.toml -q --json ";
  auto r = run_command(compare + path("one.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_command(mpirun(2) + compare + path("two.json"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto one = nlohmann::json::parse(read(path("one.json"))), two = nlohmann::json::parse(read(path("two.json")));
  EXPECT_EQ(one["fe"]["ranks"], 1);
  EXPECT_EQ(two["fe"]["ranks"], 2);
  EXPECT_EQ(one["summary"], two["summary"]);
  EXPECT_EQ(one["calibrated"]["summary"], two["calibrated"]["summary"]);
  const auto near = [](const nlohmann::json& a, const nlohmann::json& b, double tolerance, const std::string& what) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_NEAR(y, x, tolerance * std::abs(x)) << what;
  };
  ASSERT_EQ(one["pairs"].size(), two["pairs"].size());
  for (std::size_t i = 0; i < one["pairs"].size(); ++i) near(one["pairs"][i]["fe_hz"], two["pairs"][i]["fe_hz"], 1e-8, "FE pair " + std::to_string(i));
  ASSERT_EQ(one["stiffness"].size(), two["stiffness"].size());
  int condensed = 0;
  for (std::size_t i = 0; i < one["stiffness"].size(); ++i)
    if (one["stiffness"][i]["fe"].is_number()) {
      near(one["stiffness"][i]["fe"], two["stiffness"][i]["fe"], 1e-6, one["stiffness"][i]["component"].get<std::string>());
      ++condensed;
    }
  EXPECT_GT(condensed, 0) << "no FE stiffness in the table";
  near(one["calibrated"]["mesh_compliance_m_per_n"][0], two["calibrated"]["mesh_compliance_m_per_n"][0], 1e-6, "mesh compliance");
  ASSERT_EQ(one["calibrated"]["pairs"].size(), two["calibrated"]["pairs"].size());
  ASSERT_GT(one["calibrated"]["pairs"].size(), 0u);
  for (std::size_t i = 0; i < one["calibrated"]["pairs"].size(); ++i)
    near(one["calibrated"]["pairs"][i]["lumped_hz"], two["calibrated"]["pairs"][i]["lumped_hz"], 1e-6, "calibrated mode " + std::to_string(i));
}

TEST_F(FemMpi, BadInputIsOneLineAndExit2FromEveryRank) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string n1 = kScenes + "n1_spur_pair.toml";
  // each rank's exit status into a file of its own (sh then exits 0, so mpirun adds nothing)
  const std::string status_file = path("status.") + "$OMPI_COMM_WORLD_RANK";
  const std::string bad_modes = write("bad_modes.toml", "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n"
                                                        "[fem]\nmodes = 0\n");
  for (const std::string& arguments :
       {"fem " + n1 + " --mesh " + path("missing.msh") + " -q", "fem " + bad_modes + " --mesh " + path("missing.msh") + " -q",
        "compare " + path("missing.toml") + " -q"}) {
    for (int k = 0; k < 2; ++k) fs::remove(path("status." + std::to_string(k)));
    const auto r = run_command(mpirun(2) + "sh -c '" + GEARVIB_EXECUTABLE + " " + arguments + "; echo $? > " + status_file + "'");
    EXPECT_EQ(r.status, 0) << arguments << ": " << r.output << " (124: a rank hung)";
    for (int k = 0; k < 2; ++k) EXPECT_EQ(read(path("status." + std::to_string(k))), "2\n") << arguments << ", rank " << k;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << arguments << ": " << r.output;
    EXPECT_EQ(r.output.rfind("gearvib: error: ", 0), 0u) << arguments << ": " << r.output;
  }
}

/// The ties are decided on the ranks, each on its own cells, with the claims on a coordinate
/// decided by its owner: a rim patch, a face-based tie whose faces an angle about the axis
/// selects, gives the modes of one process on two and three ranks; a patch too narrow to hold a
/// node is the error of one process, one line from rank 0 and exit 2 from every rank, whichever
/// rank's cells the patch lies on.
TEST_F(FemMpi, TheRanksTieTheCoordinatesOfTheirOwnCellsAsOneProcessDoes) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string n1 = read(kScenes + "n1_spur_pair.toml");
  const std::string patch = write("patch.toml", n1 + "\n[fem]\nmesh_tie = \"patch\"\nmodes = 8\n");
  for (const int ranks : {2, 3}) {
    const auto [one, on_ranks] = one_and_on_ranks(patch + " --mesh " + coarse_n1_mesh(), ranks);
    EXPECT_EQ(one["constrained_dofs"], on_ranks["constrained_dofs"]) << ranks;
    EXPECT_EQ(one["dofs"], on_ranks["dofs"]) << ranks;
    expect_identical(one, on_ranks);
  }
  const std::string narrow = write("narrow.toml", n1 + "\n[fem]\nmesh_tie = \"patch\"\npatch_pitches = 0.05\n");
  const std::string fem = std::string(GEARVIB_EXECUTABLE) + " fem " + narrow + " -q --modes 3";  // the scene's own, finer mesh
  const auto alone = run_command(fem);
  ASSERT_EQ(alone.status, 2) << alone.output;
  EXPECT_NE(alone.output.find("its rim patch (fem.patch_pitches) holds no FE node to tie 'pinion1.mesh_node' to"), std::string::npos)
      << alone.output;
  const std::string status_file = path("status.") + "$OMPI_COMM_WORLD_RANK";
  for (const int ranks : {2, 3}) {
    for (int k = 0; k < ranks; ++k) fs::remove(path("status." + std::to_string(k)));
    const auto r = run_command(mpirun(ranks) + "sh -c '" + fem + "; echo $? > " + status_file + "'");
    EXPECT_EQ(r.status, 0) << r.output << " (124: a rank hung)";
    for (int k = 0; k < ranks; ++k) EXPECT_EQ(read(path("status." + std::to_string(k))), "2\n") << ranks << " ranks, rank " << k;
    EXPECT_EQ(r.output, alone.output) << ranks << " ranks";
  }
}

/// MUMPS stopping for its own reasons is named by its code, and not blamed on the matrix: here
/// its working memory limited to 1 MB per rank (ICNTL(23), set through PETSC_OPTIONS with the
/// prefix of SLEPc's spectral transformation, as docs/scale.md says), on one process and on two.
TEST_F(FemMpi, AMumpsFailureIsNamedByItsCodeNotAsAnIndefiniteMatrix) {
  ASSERT_FALSE(std::string(GEARVIB_MPIEXEC).empty()) << "no mpirun: scripts/install-deps.sh installs openmpi-bin";
  const std::string n1 = kScenes + "n1_spur_pair.toml";
  auto r = run_gearvib("mesh " + n1 + " -o " + path("n1.msh"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string fem = std::string(GEARVIB_EXECUTABLE) + " fem " + n1 + " --mesh " + path("n1.msh") + " -q";
  const std::string options = "export PETSC_OPTIONS='-st_mat_mumps_icntl_23 1'; ";
  for (const std::string& command : {options + mpi_leak_stacks() + fem + " --eigensolver slepc", options + mpirun(2) + fem}) {
    r = run_command(command);
    EXPECT_NE(r.status, 0) << command;
    EXPECT_NE(r.output.find("K - sigma M could not be factored: MUMPS stopped with INFOG(1) = -19"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the memory ICNTL(23) allows is too small"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("positive definite"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace gearvib::test
