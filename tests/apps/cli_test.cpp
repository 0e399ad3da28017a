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
  // a prefix's folder is created, as --report DIR creates its folder; --svg is the same flag
  const fs::path fresh = scratch() / "no_such_dir";
  fs::remove_all(fresh);
  r = run("modes " + scene("n1_spur_pair.toml") + " --svg " + (fresh / "x_").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(fresh / "x_mode_06.svg"));
  EXPECT_NE(r.output.find("gearvib modes: wrote " + (fresh / "x_mode_06.svg").string() + " ... x_mode_14.svg (9 files)"),
            std::string::npos)
      << r.output;
  // a prefix whose folder is a file is refused by name
  std::ofstream(scratch() / "a_file") << "x";
  r = run("modes " + scene("n1_spur_pair.toml") + " -q --svg " + (scratch() / "a_file" / "x_").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("a_file: the plot folder is a file"), std::string::npos) << r.output;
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
  EXPECT_EQ(first_line(r), "gearvib: error: --modes: 5: keeps only rigid-body modes: the model has 5 "
                           "(their response is no dynamics, only k e); keep at least 6 (" + n1 + ")");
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
                           "response, sweep, campbell, init, fem, mesh, compare, convergence, update");
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --band=100:200 --plott x");
  EXPECT_EQ(first_line(r), "gearvib: error: unknown option '--plott' of 'sweep' (did you mean '--plot'?)");
  r = run("response " + n1 + " --from -5");  // a negative number is a value, not an option
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: --from: -5: must be > 0 Hz");
}

TEST(Cli, EveryFlagErrorNamesTheFlagTheValueAndTheRuleAndTheRealCommand) {
  const std::string n1 = scene("n1_spur_pair.toml");
  const std::string sweep = "sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies ";
  const std::pair<std::string, std::string> cases[] = {
      {"response " + n1 + " --points 0", "--points: 0: must lie in 2..10000000"},
      {"response " + n1 + " --from 100 --to 50", "--to: 50: must be above --from (100 Hz)"},
      {"response " + n1 + " --excite 3", "--excite: 3: must be a mesh 1..1 (" + n1 + ")"},
      {"response " + n1 + " --axis speed", "--axis: speed: must be one of mesh, excitation"},
      {"response " + n1 + " --set mesh[1].stiffness=abc", "--set: mesh[1].stiffness=abc: not a number"},
      {"response " + n1 + " --set mesh[1].pressure_angle=95", "--set: mesh[1].pressure_angle = 95: must lie in (0, 90) degrees"},
      {"modes " + n1 + " --shaft-model stiff", "--shaft-model: stiff: must be one of timoshenko, rigid"},
      {"modes " + n1 + " --set mesh[1].pressure_angle", "--set: mesh[1].pressure_angle: expected PATH=VALUE"},
      {sweep + "--threads -1", "--threads: -1: must be >= 1 (worker threads; omit it for all cores)"},
      {sweep + "--band 100:x", "--band: 100:x: expected FROM:TO or TO, in Hz"},
      {sweep + "--band 300:100", "--band: 300:100: need 0 <= FROM < TO (Hz)"},
      {"campbell " + n1 + " --min-share 2", "--min-share: 2: must lie in [0, 1]"},
  };
  for (const auto& [arguments, message] : cases) {
    const CommandResult r = run(arguments);
    EXPECT_EQ(r.status, 2) << arguments;
    EXPECT_EQ(first_line(r), "gearvib: error: " + message) << arguments;
  }
  // a parse error names the command that was run
  const CommandResult r = run("campbell " + n1 + " --min-share 2");
  EXPECT_NE(r.output.find("Run 'gearvib campbell --help' for usage."), std::string::npos) << r.output;
}

TEST(Cli, SetChangesTheSceneOfModesAndCampbellAsItDoesResponses) {
  const std::string n1 = scene("n1_spur_pair.toml");
  const std::string plain = (scratch() / "set_plain.json").string(), stiff = (scratch() / "set_stiff.json").string();
  ASSERT_EQ(run("modes -q " + n1 + " --json " + plain).status, 0);
  ASSERT_EQ(run("modes -q " + n1 + " --set mesh[1].stiffness=4e9 --json " + stiff).status, 0);
  const auto f = [](const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in)["frequencies_hz"].get<std::vector<double>>();
  };
  const auto a = f(plain), b = f(stiff);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(b.back(), 1.05 * a.back());  // a stiffer mesh raises the mesh mode
  const std::string json = (scratch() / "set_campbell.json").string();
  CommandResult r = run("campbell -q " + n1 + " --set mesh[1].stiffness=4e9 --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;  // -q: nothing but errors and warnings
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  ASSERT_FALSE(j["modes"].empty());
  EXPECT_EQ(j["modes"][0]["mode"], 6);  // numbered with the 5 rigid-body modes, as gearvib modes
  const int last = j["modes"].back()["mode"].get<int>();
  EXPECT_NEAR(j["modes"].back()["frequency_hz"].get<double>(), b[last - 1], 1e-6 * b[last - 1]);
}

TEST(Cli, SweepChecksItsOutputsFirstAndGivesItsFailuresOnStderrEvenQuiet) {
  const std::string n1 = scene("n1_spur_pair.toml");
  fs::remove_all(scratch() / "nodir");
  CommandResult r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --csv " +
                        (scratch() / "nodir" / "p.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("the folder does not exist"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("points in"), std::string::npos) << r.output;  // no sweep ran
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --csv " + n1);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output.find("points in"), std::string::npos) << r.output;
  // a plot prefix's folder is created, and each plot's legend numbers the modes both ways
  r = run("sweep " + n1 + " --set mesh[1].pressure_angle=15:25:5 --measure frequencies --svg " + (scratch() / "nodir" / "p_").string());
  EXPECT_EQ(r.status, 0) << r.output;
  std::ifstream in(scratch() / "nodir" / "p_frequencies.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(svg.find("flexible mode 1 (mode 6)"), std::string::npos);
  EXPECT_NE(r.output.find("f<k>_hz is flexible mode k: mode 5 + k"), std::string::npos) << r.output;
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
  // unity ratio: both meshes' k-th lines are one line, drawn once and named for both, at its end too
  EXPECT_NE(text.find(">mesh 1, 2 x f_m = mesh 2, 2 x f_m</text>"), std::string::npos);
  EXPECT_NE(text.find(">m1,m2 2x</text>"), std::string::npos);
  EXPECT_EQ(text.find(">mesh 2, 1 x f_m</text>"), std::string::npos);
  // the scene's operating speed is marked, and --rpm marks another
  EXPECT_NE(text.find(">operating speed 1000 rpm</text>"), std::string::npos);
  r = run("campbell " + scene("n2_dual_mesh.toml") + " -q --rpm 2500 --svg " + svg);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream again(svg);
  EXPECT_NE(std::string((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>()).find(">operating speed 2500 rpm</text>"),
            std::string::npos);
  EXPECT_EQ(first_line(run("campbell " + scene("n2_dual_mesh.toml") + " --rpm 0")), "gearvib: error: --rpm: 0: must be > 0 rpm");
  r = run("campbell " + scene("n2_dual_mesh.toml") + " --from-rpm 7000 --to-rpm 6000");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: --to-rpm: 6000: need 0 <= from < to (rpm); from is 7000 (" + scene("n2_dual_mesh.toml") + ")");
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
  // the modes holding mesh strain energy are marked where the first two harmonics meet them
  EXPECT_NE(text.str().find(">mesh modes met by harmonic k = 1, 2</text>"), std::string::npos);
  EXPECT_NE(text.str().find(">mode 23</text>"), std::string::npos) << "the 2500 Hz peak of the dual-mesh rig";
  EXPECT_NE(text.str().find(">mode 23, k = 2</text>"), std::string::npos);
}

TEST(Cli, ModesWritesItsShapesAsSolidsForParaViewOneFileOrASeries) {
  const fs::path dir = scratch() / "vtu";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string vtu = (dir / "n1.vtu").string(), pvd = (dir / "n1.pvd").string();
  CommandResult r = run("modes " + scene("n1_spur_pair.toml") + " --vtu " + vtu + " --pvd " + pvd);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gearvib modes: wrote " + pvd + " (and 9 .vtu files beside it)"), std::string::npos) << r.output;
  std::ifstream in(vtu);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // all 14 modes, numbered as the table; two solid discs of 32 wedges, no counter-shaft
  EXPECT_NE(text.find("Name=\"mode_01\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"mode_14\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"frequency_hz\" NumberOfTuples=\"14\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfCells=\"64\""), std::string::npos);
  int series = 0;
  for (const auto& entry : fs::directory_iterator(dir)) series += entry.path().filename().string().rfind("n1_mode_", 0) == 0;
  EXPECT_EQ(series, 9);
  EXPECT_TRUE(fs::exists(dir / "n1_mode_06.vtu"));
  r = run("modes " + scene("n1_spur_pair.toml") + " --pvd " + (dir / "x.vtk").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(first_line(r), "gearvib: error: " + (dir / "x.vtk").string() + ": a mode series is a .pvd file (its .vtu files are written beside it)");
}

TEST(Cli, InitWritesASceneEveryCommandRunsAndNeverReplacesAFile) {
  for (const int n : {1, 2, 3}) {
    const fs::path file = scratch() / ("init_" + std::to_string(n) + ".toml");
    fs::remove(file);
    CommandResult r = run("init " + file.string() + " --meshes " + std::to_string(n));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("gearvib init: wrote " + file.string()), std::string::npos) << r.output;
    r = run("modes " + file.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(std::to_string(12 * n + 2) + " coordinates"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    EXPECT_EQ(run("response " + file.string() + " -q").status, 0);
    EXPECT_EQ(run("campbell " + file.string() + " -q").status, 0);
    // an existing file is refused and left as it was
    std::ifstream before_in(file);
    const std::string before((std::istreambuf_iterator<char>(before_in)), std::istreambuf_iterator<char>());
    r = run("init " + file.string());
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(first_line(r), "gearvib: error: " + file.string() +
                                 ": already exists: gearvib init writes only a new file (nothing you wrote is replaced)");
    std::ifstream after_in(file);
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(after_in)), std::istreambuf_iterator<char>()), before);
  }
  // - is standard output, the same text
  const CommandResult r = run("init - --meshes 2");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(scratch() / "init_2.toml");
  const std::string file_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(r.output, file_text);
  EXPECT_EQ(first_line(run("init x.toml --meshes 0")), "gearvib: error: --meshes: 0: must lie in 1..200");
}

TEST(Cli, ASceneWithManyErrorsGetsThemAllAndAnImplausibleOneAWarning) {
  const fs::path file = scratch() / "many_errors.toml";
  std::ofstream(file) << "title = \"a start\"\n[material]\nyoungs_modulus = -1\npoisson_ratio = 0.3\ndensity = 7850\n";
  CommandResult r = run("modes " + file.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "gearvib: error: " + file.string() + ": engine: required key is missing (a table [engine])\n"
                      "gearvib: error: " + file.string() + ": load: required key is missing (a table [load])\n"
                      "gearvib: error: " + file.string() + ": mesh: required key is missing (at least one [[mesh]] table)\n");
  // a gear pair of two modules runs, with a warning that names the line and both modules
  const fs::path init = scratch() / "warning_base.toml";
  fs::remove(init);
  ASSERT_EQ(run("init " + init.string() + " -q").status, 0);
  std::ifstream in(init);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("pitch_radius = 0.0675");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 21, "pitch_radius = 0.0800");
  const fs::path modules = scratch() / "two_modules.toml";
  std::ofstream(modules) << text;
  r = run("modes " + modules.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gearvib: warning: " + modules.string() + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(module 3 mm) and the gear's 45 on 0.08 m (module 3.556 mm) cannot mesh"), std::string::npos)
      << r.output;
}

TEST(Cli, ResponseJsonHoldsWhatItsCsvAndSummaryHoldAndQuietPrintsNothing) {
  const std::string csv = (scratch() / "rj.csv").string(), json = (scratch() / "rj.json").string();
  const std::string args = "response " + scene("n2_dual_mesh.toml") + " --from 500 --to 3000 --points 50 --csv " + csv + " --json " + json;
  CommandResult r = run(args);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gearvib response: wrote " + json), std::string::npos) << r.output;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["x_hz"].size(), 50u);
  ASSERT_EQ(j["curves"].size(), 1u);
  const auto& outputs = j["curves"][0]["outputs"];
  ASSERT_EQ(outputs.size(), 2u);  // force:1 and force:2
  EXPECT_EQ(outputs[0]["label"], "force:1");
  // the CSV's column and the JSON's magnitudes are the same numbers
  std::ifstream c(csv);
  std::string line;
  std::getline(c, line);
  std::getline(c, line);
  const double first = std::stod(line.substr(line.find(',') + 1));
  EXPECT_NEAR(outputs[0]["magnitude"][0].get<double>(), first, 1e-6 * first);
  const auto m = outputs[0]["magnitude"].get<std::vector<double>>();
  EXPECT_DOUBLE_EQ(outputs[0]["peak"].get<double>(), *std::max_element(m.begin(), m.end()));
  EXPECT_EQ(j["curves"][0]["mesh_power"].size(), 2u);
  fs::remove(csv), fs::remove(json);
  r = run(args + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  EXPECT_TRUE(fs::exists(json));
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
