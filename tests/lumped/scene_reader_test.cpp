// Scene reading: every example scene loads; every kind of bad input is rejected with the exact
// sentence that names the file, the line, the key path, the value and the rule, one line each.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "gearvib/lumped/read_scene.hpp"

namespace gearvib {
namespace {

// A valid n = 2 scene; the line numbers in the expected messages refer to this text.
constexpr const char* kBase = R"(title = "test"
[material]
youngs_modulus = 2.06e11
poisson_ratio = 0.3
density = 7850.0
[engine]
inertia = 0.1
torsional_stiffness = 2.0e3
[load]
inertia = 0.1
torsional_stiffness = 2.0e3
[[mesh]]
rotation = "cw"
pressure_angle = 20.0
stiffness = 4.0e8
  [mesh.pinion]
  teeth = 50
  pitch_radius = 0.075
  face_width = 0.02
  bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }
  [mesh.gear]
  teeth = 50
  pitch_radius = 0.075
  face_width = 0.02
[[mesh]]
position_angle = 30.0
pressure_angle = 20.0
helix_angle = 15.0
stiffness = 4.0e8
  [mesh.pinion]
  teeth = 50
  pitch_radius = 0.075
  face_width = 0.02
  [mesh.gear]
  teeth = 50
  pitch_radius = 0.075
  face_width = 0.02
  [[mesh.transmission_error]]
  harmonic = 1
  amplitude = 1.0e-6
[[countershaft]]
length = 0.19
diameter = 0.04
model = "timoshenko"
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = kBase;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text) {
  try {
    io::parse_scene(text, "scene.toml");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(SceneReader, ReadsTheBaseScene) {
  const auto scene = io::parse_scene(kBase, "scene.toml");
  ASSERT_EQ(scene.n_meshes(), 2);
  EXPECT_EQ(scene.title, "test");
  EXPECT_EQ(scene.meshes[0].rotation, lumped::Rotation::cw);
  // A later mesh without `rotation` turns opposite to the mesh before (external gears).
  EXPECT_EQ(scene.meshes[1].rotation, lumped::Rotation::ccw);
  EXPECT_DOUBLE_EQ(scene.meshes[1].position_angle, 30.0);
  EXPECT_DOUBLE_EQ(scene.meshes[1].helix_angle, 15.0);
  EXPECT_DOUBLE_EQ(scene.meshes[0].helix_angle, 0.0);
  EXPECT_DOUBLE_EQ(scene.meshes[0].pinion.bearing.y, 5.0e8);
  EXPECT_DOUBLE_EQ(scene.meshes[0].gear.bearing.y, 0.0);  // absent bearing: zero
  ASSERT_EQ(scene.meshes[1].transmission_error.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.meshes[1].transmission_error[0].phase, 0.0);
  ASSERT_EQ(scene.countershafts.size(), 1u);
  EXPECT_EQ(scene.countershafts[0].elements, 1);
  EXPECT_FALSE(scene.modal_ratio.has_value());
}

TEST(SceneReader, AcceptsIntegersForNumbers) {
  const auto scene = io::parse_scene(replaced("density = 7850.0", "density = 7850"), "s.toml");
  EXPECT_DOUBLE_EQ(scene.material.density, 7850.0);
}

TEST(SceneReader, ReadsEveryExampleScene) {
  const std::filesystem::path dir = std::filesystem::path(GEARVIB_SOURCE_DIR) / "scenes";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(io::read_scene(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 4);
}

struct BadScene {
  const char* from;
  const char* to;
  const char* message;
};

class SceneReaderRejects : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneReaderRejects, WithTheExactSentence) {
  const BadScene& c = GetParam();
  EXPECT_EQ(error_of(replaced(c.from, c.to)), c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneReaderRejects,
    ::testing::Values(
        // millimetres given as metres, and a disc that ends inside its own teeth
        BadScene{"  teeth = 50\n  pitch_radius = 0.075\n  face_width = 0.02\n  bearing",
                 "  teeth = 50\n  pitch_radius = 75\n  face_width = 0.02\n  bearing",
                 "scene.toml:18: mesh[1].pinion.pitch_radius = 75: must be at most 10 m (lengths are in metres: 75 mm is 0.075 m)"},
        BadScene{"  teeth = 50\n  pitch_radius = 0.075\n  face_width = 0.02\n  bearing",
                 "  teeth = 50\n  pitch_radius = 0.075\n  outer_radius = 0.05\n  face_width = 0.02\n  bearing",
                 "scene.toml:19: mesh[1].pinion.outer_radius = 0.05: must reach the root circle 0.07125 m of the pitch radius "
                 "0.075 m and 50 teeth (the teeth, where the mesh acts, stand on it)"},
        BadScene{"  pitch_radius = 0.075\n  face_width = 0.02\n  bearing",
                 "  pitch_radius = 0.075\n  face_width = 0.02\n  stifness = 4e8\n  bearing",
                 "scene.toml:20: mesh[1].pinion.stifness: unknown key; mesh[1].pinion takes: teeth "
                 "pitch_radius face_width outer_radius bore_radius mass inertia material bearing"},
        BadScene{"stiffness = 4.0e8\n  [mesh.pinion]", "stifness = 4.0e8\n  [mesh.pinion]",
                 "scene.toml:15: mesh[1].stifness: unknown key (did you mean 'stiffness'?); mesh[1] "
                 "takes: rotation position_angle pressure_angle helix_angle stiffness pinion gear "
                 "transmission_error"},
        BadScene{"pressure_angle = 20.0\nhelix_angle = 15.0", "pressure_angle = 95\nhelix_angle = 15.0",
                 "scene.toml:27: mesh[2].pressure_angle = 95: must lie in (0, 90) degrees"},
        BadScene{"position_angle = 30.0", "position_angle = \"30\"",
                 "scene.toml:26: mesh[2].position_angle = \"30\": must be a number (found a string)"},
        BadScene{"rotation = \"cw\"", "rotation = \"clockwise\"",
                 "scene.toml:13: mesh[1].rotation = \"clockwise\": must be \"cw\" or \"ccw\""},
        BadScene{"rotation = \"cw\"\n", "",
                 "scene.toml:12: mesh[1].rotation: required key is missing (\"cw\" or \"ccw\", the "
                 "pinion's mean rotation; required on mesh 1)"},
        BadScene{"rotation = \"cw\"", "rotation = \"cw\"\nposition_angle = 10",
                 "scene.toml:14: mesh[1].position_angle = 10: must be 0 on mesh 1 (its "
                 "pinion-to-gear line defines the Y axis)"},
        BadScene{"  teeth = 50\n  pitch_radius = 0.075\n  face_width = 0.02\n  bearing",
                 "  teeth = 50.5\n  pitch_radius = 0.075\n  face_width = 0.02\n  bearing",
                 "scene.toml:17: mesh[1].pinion.teeth = 50.5: must be an integer (found a number)"},
        BadScene{"bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }", "bearing = { x = 1.0e8, y = -5.0e8 }",
                 "scene.toml:20: mesh[1].pinion.bearing.y = -5e+08: must not be negative N/m"},
        BadScene{"bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }", "bearing = { x = nan }",
                 "scene.toml:20: mesh[1].pinion.bearing.x = nan: must be a finite number"},
        BadScene{"bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }", "bearing = { tilt = [1.0, 2.0, 3.0] }",
                 "scene.toml:20: mesh[1].pinion.bearing.tilt = [...]: must be an array of 2 numbers "
                 "[k_theta_y, k_theta_z] in N m/rad"},
        BadScene{"density = 7850.0", "density = inf",
                 "scene.toml:5: material.density = inf: must be a finite number"},
        BadScene{"poisson_ratio = 0.3", "poisson_ratio = 0.5",
                 "scene.toml:4: material.poisson_ratio = 0.5: must lie in (-1, 0.5)"},
        BadScene{"[engine]\ninertia = 0.1", "[engine]\ninertia = 0.0",
                 "scene.toml:7: engine.inertia = 0: must be greater than 0 kg m^2 (a massless "
                 "coordinate has no natural frequency)"},
        BadScene{"[load]\ninertia = 0.1\n", "[load]\n",
                 "scene.toml:9: load.inertia: required key is missing (torsional inertia, kg m^2)"},
        BadScene{"[[countershaft]]\nlength = 0.19\ndiameter = 0.04\nmodel = \"timoshenko\"\n", "",
                 "scene.toml: countershaft: 0 [[countershaft]] given for 2 meshes: must be n - 1 = 1"},
        BadScene{"model = \"timoshenko\"", "model = \"rigid\"\nelements = 4",
                 "scene.toml:45: countershaft[1].elements = 4: a rigid counter-shaft has no "
                 "elements (use model = \"timoshenko\")"},
        BadScene{"diameter = 0.04", "diameter = 0.04\nbore_diameter = 0.05",
                 "scene.toml:44: countershaft[1].bore_diameter = 0.05: must be smaller than the "
                 "diameter 0.04 m"},
        BadScene{"diameter = 0.04", "diameter = 0.2",
                 "scene.toml:21: mesh[1].gear: the radius 0.1 m of countershaft[1] must be smaller "
                 "than the body's outer radius 0.075 m (give bore_radius, outer_radius, or mass "
                 "and inertia)\n"
                 "scene.toml:30: mesh[2].pinion: the radius 0.1 m of countershaft[1] must be smaller "
                 "than the body's outer radius 0.075 m (give bore_radius, outer_radius, or mass "
                 "and inertia)"},
        BadScene{"  harmonic = 1\n", "  harmonic = 1\n  harmonic = 2\n",
                 "scene.toml:40: not valid TOML: Error while parsing key-value pair: cannot redefine existing integer 'harmonic'"},
        BadScene{"  harmonic = 1\n  amplitude = 1.0e-6\n",
                 "  harmonic = 1\n  amplitude = 1.0e-6\n  [[mesh.transmission_error]]\n  harmonic = 1\n  amplitude = 2e-6\n",
                 "scene.toml:42: mesh[2].transmission_error[2].harmonic = 1: this harmonic is "
                 "already given for mesh[2]"},
        BadScene{"[[countershaft]]", "[countershaft]",
                 "scene.toml:41: countershaft = {...}: must be an array of tables, written "
                 "[[countershaft]] (found a table)"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\norder = 3",
                 "scene.toml:3: fem.order = 3: must be 1 or 2"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\nelement_size = -0.01",
                 "scene.toml:3: fem.element_size = -0.01: must be greater than 0 m"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\nmodes = 0",
                 "scene.toml:3: fem.modes = 0: must lie in 1...2000"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\ncurvature_elements = 3",
                 "scene.toml:3: fem.curvature_elements = 3: must lie in 6...360"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\ncorner_refinement = 0.0",
                 "scene.toml:3: fem.corner_refinement = 0: must lie in (0, 1]: the element size at the shaft-disc corners "
                 "as a fraction of fem.element_size (1 grades nothing)"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\ncorner_refinement = 1.5",
                 "scene.toml:3: fem.corner_refinement = 1.5: must lie in (0, 1]: the element size at the shaft-disc corners "
                 "as a fraction of fem.element_size (1 grades nothing)"},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\ncoupling_surface = \"hub\"",
                 "scene.toml:3: fem.coupling_surface = \"hub\": must be \"split\" or \"rim\" or \"bore\" or \"body\""},
        BadScene{"title = \"test\"", "title = \"test\"\n[fem]\nelement_sise = 0.01",
                 "scene.toml:3: fem.element_sise: unknown key (did you mean 'element_size'?); fem "
                 "takes: order element_size curvature_elements modes coupling_surface mesh_tie patch_pitches hub_radius shaft_ends geometry corner_refinement mesh_file"},
        BadScene{"stiffness = 4.0e8\n  [mesh.pinion]", "stiffness = 4.0e8\n  [mesh.pinion\n",
                 "scene.toml:16: not valid TOML: Error while parsing table header: expected ']', saw '\\n'"},
        // [effective]: a stiffness of this scene, a factor in range
        BadScene{"model = \"timoshenko\"\n", "model = \"timoshenko\"\n[effective]\n[effective.factors]\n\"mesh[1].gear.bearing.w\" = 0.5\n",
                 "scene.toml:47: effective.factors.\"mesh[1].gear.bearing.w\": 'mesh[1].gear.bearing.w' is not a stiffness of the scene's "
                 "lumped model (did you mean 'mesh[1].gear.bearing.x'?) "
                 "(the stiffnesses: mesh[i].stiffness, mesh[i].pinion|gear.bearing.x|y|z|tilt[1]|tilt[2], "
                 "countershaft[i].axial_stiffness|torsional_stiffness|bending_stiffness, engine.torsional_stiffness, load.torsional_stiffness)"},
        BadScene{"model = \"timoshenko\"\n", "model = \"timoshenko\"\n[effective]\n[effective.factors]\n\"mesh[3].stiffness\" = 0.5\n",
                 "scene.toml:47: effective.factors.\"mesh[3].stiffness\": 'mesh[3].stiffness' is not a stiffness of the scene's lumped "
                 "model (did you mean 'mesh[1].stiffness'?) "
                 "(the stiffnesses: mesh[i].stiffness, mesh[i].pinion|gear.bearing.x|y|z|tilt[1]|tilt[2], "
                 "countershaft[i].axial_stiffness|torsional_stiffness|bending_stiffness, engine.torsional_stiffness, load.torsional_stiffness)"},
        BadScene{"model = \"timoshenko\"\n", "model = \"timoshenko\"\n[effective]\n[effective.factors]\n\"mesh[1].stiffness\" = 0.0\n",
                 "scene.toml:47: effective.factors.\"mesh[1].stiffness\" = 0: a factor on the stiffness must lie in [1e-6, 1e6]"},
        BadScene{"model = \"timoshenko\"\n", "model = \"timoshenko\"\n[effective]\nfactor = 1\n", "scene.toml:46: effective.factor: unknown key (did you mean 'factors'?); effective takes: origin factors"},
        BadScene{"model = \"timoshenko\"\n", "model = \"timoshenko\"\n[effective]\norigin = \"x\"\n", "scene.toml:45: effective.factors: required key is missing (a table [effective.factors])"}));

TEST(SceneReader, ReadsFemSettingsAndResolvesTheMeshFileAgainstTheScene) {
  const auto scene = io::parse_scene(
      "[material]\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\ndensity = 7850\n"
      "[fem]\norder = 1\nelement_size = 0.004\nmodes = 12\ncoupling_surface = \"bore\"\n"
      "mesh_file = \"blank.msh\"\n",
      "dir/sub/body.toml", io::SceneContent::transmission_or_material);
  EXPECT_TRUE(scene.material_only);
  EXPECT_EQ(scene.fem.order, 1);
  EXPECT_DOUBLE_EQ(*scene.fem.element_size, 0.004);
  EXPECT_EQ(scene.fem.modes, 12);
  EXPECT_EQ(scene.fem.coupling_surface, lumped::CouplingSurface::bore);
  EXPECT_EQ(*scene.fem.mesh_file, "dir/sub/blank.msh");
}

TEST(SceneReader, AMaterialOnlySceneIsRefusedWhereATransmissionIsNeeded) {
  const std::string text = "[material]\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\ndensity = 7850\n";
  EXPECT_EQ(error_of(text),
            "scene.toml: engine: required key is missing (a table [engine])\n"
            "scene.toml: load: required key is missing (a table [load])\n"
            "scene.toml: mesh: required key is missing (at least one [[mesh]] table)");
  EXPECT_NO_THROW(io::parse_scene(text, "scene.toml", io::SceneContent::transmission_or_material));
  // A material-only scene takes nothing else.
  try {
    io::parse_scene(text + "[damping]\nmodal_ratio = 0.01\n", "scene.toml",
                    io::SceneContent::transmission_or_material);
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scene.toml:5: damping: unknown key; the top level takes: title material fem");
  }
}

TEST(SceneReader, NamesAMissingTopLevelTableWithoutALine) {
  // every missing table in one run, one line each
  EXPECT_EQ(error_of("title = \"only a title\"\n"),
            "scene.toml: material: required key is missing (a table [material])\n"
            "scene.toml: engine: required key is missing (a table [engine])\n"
            "scene.toml: load: required key is missing (a table [load])\n"
            "scene.toml: mesh: required key is missing (at least one [[mesh]] table)");
}

TEST(SceneReader, ReportsEveryTablesErrorAndEveryRuleInOneRun) {
  // A wrong type in [engine] and an unknown key in [load]: both, in the file's order of tables.
  std::string text = replaced("inertia = 0.1\ntorsional_stiffness = 2.0e3\n[load]\ninertia = 0.1\n",
                              "inertia = \"heavy\"\ntorsional_stiffness = 2.0e3\n[load]\ninertia = 0.1\nmass = 3\n");
  std::string error = error_of(text);
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  EXPECT_EQ(error.rfind("scene.toml:7: engine.inertia", 0), 0u) << error;
  EXPECT_NE(error.find("\nscene.toml:11: load.mass: unknown key"), std::string::npos) << error;
  // Two rules broken where every table reads: both named with their lines.
  text = replaced("pressure_angle = 20.0\nstiffness = 4.0e8\n", "pressure_angle = 95.0\nstiffness = -4.0e8\n");
  error = error_of(text);
  EXPECT_EQ(error,
            "scene.toml:14: mesh[1].pressure_angle = 95: must lie in (0, 90) degrees\n"
            "scene.toml:15: mesh[1].stiffness = -4e+08: must be greater than 0 N/m")
      << error;
  // At most 20 lines, then a count of the rest.
  std::string many = kBase;
  many = many.substr(0, many.find("[[mesh]]"));
  for (int i = 0; i < 25; ++i) many += "[[mesh]]\nbogus = 1\n";
  error = error_of(many);
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 20) << error;
  EXPECT_NE(error.find("mesh[20].bogus: unknown key"), std::string::npos) << error;
  EXPECT_EQ(error.find("mesh[21]"), std::string::npos) << error;
  EXPECT_NE(error.find("\nscene.toml: and 5 more errors"), std::string::npos) << error;
}

TEST(SceneReader, NamesAMissingTableInAnArrayElementByTheHeaderTomlSpellsIt) {
  // the second [[mesh]] without its [mesh.gear]: TOML has no header [mesh[2].gear]
  const std::string text = replaced("  [mesh.gear]\n  teeth = 50\n  pitch_radius = 0.075\n  face_width = 0.02\n  [[mesh.transmission_error]]",
                                    "  [[mesh.transmission_error]]");
  const std::string error = error_of(text);
  EXPECT_NE(error.find("mesh[2].gear: required key is missing (a table [mesh.gear], after the 2nd [[mesh]])"), std::string::npos)
      << error;
}

TEST(SceneReader, RejectsEmptyMissingAndDirectoryFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "gearvib_reader_test";
  std::filesystem::create_directories(dir);
  const auto empty = (dir / "empty.toml").string();
  std::ofstream(empty) << "\n  \n";
  auto message = [](const std::string& path) {
    try {
      io::read_scene(path);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message(empty), empty + ": the scene is empty");
  EXPECT_EQ(message(dir.string()), dir.string() + ": cannot read the scene: it is a directory");
  const auto missing = (dir / "missing.toml").string();
  EXPECT_EQ(message(missing), missing + ": cannot read the scene: no such file");
  const auto binary = (dir / "binary.toml").string();
  std::ofstream(binary, std::ios::binary) << std::string("title = \"\xff\xfe\"\n");
  EXPECT_NE(message(binary).find(binary + ":1: not valid TOML:"), std::string::npos) << message(binary);
}

}  // namespace
}  // namespace gearvib
