// The gearvib program as a user runs it: exit status, messages and the files it writes.
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;

using gearvib::test::CommandResult;

CommandResult run(const std::string& arguments) { return gearvib::test::run_gearvib(arguments); }

std::string scene(const std::string& name) {
  return std::string(GEARVIB_SOURCE_DIR) + "/scenes/" + name;
}

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / "gearvib_cli_test";
  fs::create_directories(dir);
  return dir;
}

TEST(Cli, ModesWritesJsonWithTheDocumentedKeys) {
  const std::string json = (scratch() / "n3.json").string();
  const std::string csv = (scratch() / "n3.csv").string();
  const CommandResult r = run("modes " + scene("n3_trihelical.toml") + " --json " + json + " --csv " + csv);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("30 coordinates"), std::string::npos) << r.output;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["dofs"], 30);
  EXPECT_EQ(j["coordinates"].size(), 30u);
  EXPECT_EQ(j["coordinates"][0], "engine.theta_x");
  EXPECT_EQ(j["frequencies_hz"].size(), 30u);
  EXPECT_EQ(j["rigid_body_modes"], 5);
  EXPECT_EQ(j["shapes"].size(), 30u);
  EXPECT_EQ(j["shapes"][0].size(), 30u);
  EXPECT_LT(j["max_residual"].get<double>(), 1e-12);
  const auto f = j["frequencies_hz"].get<std::vector<double>>();
  EXPECT_TRUE(std::is_sorted(f.begin(), f.end()));
  std::ifstream csv_in(csv);
  std::string header;
  std::getline(csv_in, header);
  EXPECT_EQ(header.rfind("mode,frequency_hz,digits,rigid,dominant", 0), 0u);
  EXPECT_EQ(j["precision"], "double");
  EXPECT_GT(j["min_digits"].get<double>(), 10.0);
  int rows = 0;
  for (std::string line; std::getline(csv_in, line);) ++rows;
  EXPECT_EQ(rows, 30);
}

TEST(Cli, ModesPlotDrawsEveryFlexibleModeAndChecksItsPathFirst) {
  const fs::path dir = scratch() / "shapes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  CommandResult r = run("modes " + scene("n1_spur_pair.toml") + " -q --plot " + (dir / "n1_").string());
  ASSERT_EQ(r.status, 0) << r.output;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.path().filename().string().rfind("n1_mode_", 0) == 0;
  // n = 1: 14 coordinates, 5 rigid-body modes, 9 flexible ones numbered 6..14 as in the table
  EXPECT_EQ(files, 9);
  EXPECT_FALSE(fs::exists(dir / "n1_mode_05.svg"));
  EXPECT_TRUE(fs::exists(dir / "n1_mode_14.svg"));
  std::ifstream in(dir / "n1_mode_06.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(svg.find("side view"), std::string::npos);
  EXPECT_NE(svg.find(">gear1</text>"), std::string::npos);
  r = run("modes " + scene("n1_spur_pair.toml") + " -q --plot " + (scratch() / "no_such_dir" / "x_").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
}

/// The first line of a command's output.
std::string first_line(const CommandResult& r) { return r.output.substr(0, r.output.find('\n')); }

TEST(Cli, FlagsThatMeanNothingAreRefusedWithOneLine) {
  const std::string n1 = scene("n1_spur_pair.toml");
  CommandResult r = run("response " + n1 + " --modes 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: --modes: 0: must be >= 1 (the lowest N modes, rigid-body modes counted; omit it for all)");
  EXPECT_EQ(run("response " + n1 + " --modes -3").status, 2);
  // n = 1 has 5 rigid-body modes: keeping those alone is no dynamics
  r = run("response " + n1 + " --modes 5 -q");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: " + n1 + ": --modes = 5: keeps only rigid-body modes: the model has 5 "
                           "(their response is no dynamics, only k e); keep at least 6");
  EXPECT_EQ(run("response " + n1 + " --modes 6 -q").status, 0);
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --frequencies 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: --frequencies: 0: must be >= 1 (the lowest N flexible modes; omit it for all)");
  EXPECT_EQ(run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --threads 0").status, 2);
  EXPECT_EQ(run("response " + n1 + " --excite 0").status, 2);
}

TEST(Cli, UnknownCommandsAndOptionsGetADidYouMean) {
  const std::string n1 = scene("n1_spur_pair.toml");
  CommandResult r = run("modes " + n1 + " --jsn x.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: unknown option '--jsn' of 'modes' (did you mean '--json'?)");
  r = run("mode " + n1);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: unknown command 'mode' (did you mean 'modes'?); the commands are modes, "
                           "response, sweep, campbell, fem, mesh, compare, convergence, update");
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --band=100:200 --plott x");
  EXPECT_EQ(first_line(r), "gearvib: error: unknown option '--plott' of 'sweep' (did you mean '--plot'?)");
  r = run("response " + n1 + " --from -5");  // a negative number is a value, not an option
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("need 0 < from < to"), std::string::npos) << r.output;
}

TEST(Cli, SweepChecksItsOutputsFirstAndGivesItsFailuresOnStderrEvenQuiet) {
  const std::string n1 = scene("n1_spur_pair.toml");
  CommandResult r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --csv " +
                        (scratch() / "nodir" / "p.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("the folder does not exist"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("points in"), std::string::npos) << r.output;  // no sweep ran
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --csv " + n1);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output.find("points in"), std::string::npos) << r.output;
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --plot " +
          (scratch() / "nodir" / "p_").string());
  EXPECT_EQ(r.status, 2);
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=10:90:20 --measure frequencies -q");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(first_line(r), "gearvib: error: " + n1 + ": 1 of 5 sweep points failed (their rows hold NaN); first: "
                           "mesh[1].pressure_angle = 90: must lie in (0, 90) degrees");
}

TEST(Cli, CampbellWritesItsCrossingsAndDiagram) {
  const std::string csv = (scratch() / "campbell.csv").string(), svg = (scratch() / "campbell.svg").string();
  CommandResult r = run("campbell " + scene("n2_dual_mesh.toml") + " --to-rpm 6000 --harmonics 1,2 --csv " + csv + " --svg " + svg);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("harmonics 1,2 over 0-6000 rpm"), std::string::npos) << r.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "speed_rpm,mode,frequency_hz,mesh,harmonic,mesh_strain_energy_share");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_GT(rows, 10);
  std::ifstream svg_in(svg);
  const std::string text((std::istreambuf_iterator<char>(svg_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("mesh 2, 2 x f_m"), std::string::npos);
  r = run("campbell " + scene("n2_dual_mesh.toml") + " --from-rpm 7000 --to-rpm 6000");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--to-rpm = 6000: need 0 <= from < to (rpm)"), std::string::npos) << r.output;
  EXPECT_EQ(run("campbell " + scene("n2_dual_mesh.toml") + " --harmonics 0").status, 2);
}

TEST(Cli, ShaftModelOverrideChangesTheDimension) {
  const std::string json = (scratch() / "n3_flex.json").string();
  ASSERT_EQ(run("modes -q " + scene("n3_trihelical.toml") + " --shaft-model timoshenko --json " + json).status, 0);
  std::ifstream in(json);
  EXPECT_EQ(nlohmann::json::parse(in)["dofs"], 38);
}

TEST(Cli, BadSceneExitsTwoWithOneLineNamingTheKey) {
  const fs::path bad = scratch() / "bad.toml";
  std::ifstream src(scene("n1_spur_pair.toml"));
  std::stringstream text;
  text << src.rdbuf();
  std::string s = text.str();
  s.replace(s.find("stiffness = 4.0e8"), 17, "stifness = 4.0e8");
  std::ofstream(bad) << s;
  const CommandResult r = run("modes " + bad.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find("mesh[1].stifness: unknown key (did you mean 'stiffness'?)"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.rfind("gearvib: error: " + bad.string() + ":", 0), 0u) << r.output;
}

TEST(Cli, BadFlagsAndMissingFilesExitTwo) {
  EXPECT_EQ(run("modes").status, 2);
  EXPECT_EQ(run("modes " + scene("n1_spur_pair.toml") + " --shaft-model stiff").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("modes /nonexistent/scene.toml").status, 2);
  EXPECT_EQ(run("modes " + scratch().string()).status, 2);
  EXPECT_EQ(run("--help").status, 0);
  EXPECT_EQ(run("modes --help").status, 0);
}

TEST(Cli, NeverOverwritesTheScene) {
  const fs::path copy = scratch() / "keep.toml";
  fs::copy_file(scene("n1_spur_pair.toml"), copy, fs::copy_options::overwrite_existing);
  const auto before = fs::file_size(copy);
  const CommandResult r = run("modes " + copy.string() + " --json " + copy.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("refusing to overwrite an input file"), std::string::npos) << r.output;
  EXPECT_EQ(fs::file_size(copy), before);
  EXPECT_EQ(run("modes -q " + copy.string()).status, 0);
}

}  // namespace

namespace {

TEST(Cli, ResponseWritesCsvAndSvg) {
  const std::string csv = (scratch() / "r.csv").string(), svg = (scratch() / "r.svg").string();
  const CommandResult r = run("response " + scene("n2_dual_mesh.toml") +
                              " --from 500 --to 3000 --points 200 --output tangential_acc:gear2 --csv " + csv +
                              " --svg " + svg);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("total mesh power P_m"), std::string::npos) << r.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "mesh1_frequency_hz,tangential_acc:gear2 [m/s^2]");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 200);
  std::ifstream plot(svg);
  std::stringstream text;
  text << plot.rdbuf();
  EXPECT_EQ(text.str().rfind("<svg", 0), 0u);
  EXPECT_NE(text.str().find("<polyline"), std::string::npos);
}

TEST(Cli, ResponseReachesEveryModeWithMeshStrainEnergyByDefaultAndNamesTheOnesANarrowRangeLeavesOut) {
  // n = 1: mode 14 (6.72 kHz) holds 88 % of its strain energy in the mesh, above the old 5000 Hz
  const std::string n1 = scene("n1_spur_pair.toml");
  CommandResult r = run("response " + n1);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("points from 10 to 8100 Hz"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("not reached"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("peak 8795 N at 6723.32 Hz"), std::string::npos) << r.output;
  r = run("response " + n1 + " --to 5000");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("not reached: mode 14 (6719.9 Hz) holds 88 % of its strain energy in the meshes; the range ends at 5000 Hz"),
            std::string::npos)
      << r.output;
  // a range above the mode leaves it out too, and one around it reaches it
  EXPECT_NE(run("response " + n1 + " --from 7000 --to 9000").output.find("not reached: mode 14"), std::string::npos);
  EXPECT_EQ(run("response " + n1 + " --from 6000 --to 7000").output.find("not reached: mode 14"), std::string::npos);
}

TEST(Cli, ResponseAndSweepRejectBadInputWithTwo) {
  EXPECT_EQ(run("response " + scene("n2_dual_mesh.toml") + " --output force:9").status, 2);
  EXPECT_EQ(run("response " + scene("n2_dual_mesh.toml") + " --from 100 --to 50").status, 2);
  EXPECT_EQ(run("response " + scene("n3_mixed_shafts.toml") + " --axis excitation --excite 7").status, 2);
  EXPECT_EQ(run("sweep " + scene("n3_trihelical.toml") + " --set mesh[4].position_angle=0:10:1 --measure power").status, 2);
  EXPECT_EQ(run("sweep " + scene("n3_trihelical.toml") + " --set mesh[2].position_angle=0:10 --measure power").status, 2);
  EXPECT_EQ(run("sweep " + scene("n3_trihelical.toml") + " --set mesh[2].position_angle=0:10:5 --measure speed").status, 2);
  // A point outside the scene's rules fails that point (exit 1) and says which rule.
  const CommandResult r = run("sweep " + scene("n3_trihelical.toml") + " --set mesh[2].pressure_angle=80:100:10 --measure frequencies");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("mesh[2].pressure_angle = 90: must lie in (0, 90) degrees"), std::string::npos) << r.output;
}

TEST(Cli, SweepWritesTableAndHeatMaps) {
  const std::string csv = (scratch() / "map.csv").string();
  const std::string prefix = (scratch() / "map_").string();
  const CommandResult r = run("sweep " + scene("n3_trihelical.toml") +
                              " --set mesh[2].position_angle=0:360:60 --set mesh[3].position_angle=0:360:90"
                              " --measure peak_force:3 --measure power --unit-error --band-step 10 --csv " + csv +
                              " --plot " + prefix + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "mesh[2].position_angle,mesh[3].position_angle,peak_force_3_n,power_total_w");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 7 * 5);
  EXPECT_TRUE(fs::exists(prefix + "peak_force_3_n.svg"));
  EXPECT_TRUE(fs::exists(prefix + "power_total_w.svg"));
}

TEST(Cli, SweepJsonHoldsTheTableAndTheKernelThatRanWhicheverPathTheEnvironmentAsks) {
  const std::string json = (scratch() / "map.json").string();
  const std::string args = " --set mesh[2].position_angle=0:360:90 --measure peak_force:3 --unit-error --band-step 10 -q";
  ASSERT_EQ(run("sweep " + scene("n3_trihelical.toml") + args + " --json " + json).status, 0);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(j["columns"], nlohmann::json::array({"mesh[2].position_angle", "peak_force_3_n"}));
  ASSERT_EQ(j["rows"].size(), 5u);
  EXPECT_EQ(j["n_failed"], 0);
  // the modes of the scene as given that hold mesh strain energy outside the 1-3 kHz band
  ASSERT_FALSE(j["not_reached"].empty());
  for (const auto& m : j["not_reached"]) {
    const double hz = m["hz"], share = m["mesh_share"];
    EXPECT_TRUE(hz < 1000.0 || hz > 3000.0) << hz;
    EXPECT_GE(share, 0.05);
  }
  const std::string kernel = j["kernel"];
  EXPECT_TRUE(kernel == "x86-64" || kernel == "avx2+fma" || kernel == "avx512") << kernel;
  // the portable path, asked for by name, gives the same maxima to 1e-12
  const std::string baseline = (scratch() / "map_baseline.json").string();
  ASSERT_EQ(gearvib::test::run_command("GEARVIB_KERNEL=x86-64 " + std::string(GEARVIB_EXECUTABLE) + " sweep " +
                                       scene("n3_trihelical.toml") + args + " --json " + baseline).status, 0);
  const nlohmann::json b = nlohmann::json::parse(std::ifstream(baseline));
  EXPECT_EQ(b["kernel"], "x86-64");
  for (std::size_t i = 0; i < 5; ++i) {
    const double x = j["rows"][i][1], y = b["rows"][i][1];
    EXPECT_NEAR(x, y, 1e-12 * std::abs(y)) << "row " << i;
  }
}

}  // namespace
