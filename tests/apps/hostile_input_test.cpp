// Hostile scene files through the program: each must exit 2 with one line that names the file
// and the problem, and return promptly (ctest's TIMEOUT on this suite stops a hang).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;

struct Hostile {
  const char* name;
  std::string content;
  const char* expected;  // a fragment of the one-line message
};

std::string base() {
  std::ifstream in(std::string(GEARVIB_SOURCE_DIR) + "/scenes/n1_spur_pair.toml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = base();
  const auto at = s.find(from);
  if (at == std::string::npos) return "missing " + from;
  return s.replace(at, from.size(), to);
}

std::string many(const std::string& item, int count, const std::string& sep) {
  std::string s;
  for (int i = 0; i < count; ++i) s += (i ? sep : "") + item;
  return s;
}

std::vector<Hostile> cases() {
  return {
      {"malformed", "[material\nyoungs_modulus = 1\n", "not valid TOML"},
      {"wrong_type", with("stiffness = 4.0e8", "stiffness = \"high\""),
       "mesh[1].stiffness = \"high\": must be a number (found a string)"},
      {"nan", with("density = 7850.0", "density = nan"), "material.density = nan: must be a finite number"},
      {"inf", with("stiffness = 4.0e8", "stiffness = -inf"), "mesh[1].stiffness = -inf: must be a finite number"},
      {"negative_size", with("face_width = 0.02", "face_width = -0.02"),
       "mesh[1].pinion.face_width = -0.02: must be greater than 0 m"},
      {"zero_size", with("pitch_radius = 0.045", "pitch_radius = 0"),
       "mesh[1].pinion.pitch_radius = 0: must be greater than 0 m"},
      {"massless_body", with("face_width = 0.02", "face_width = 0.02\n  inertia = [1e-3, 0.0, 1e-3]"),
       "mesh[1].pinion.inertia[2] = 0: must be greater than 0 kg m^2 (I_y)"},
      {"enormous_array", with("face_width = 0.02", "face_width = 0.02\n  inertia = [" + many("1.0", 200000, ", ") + "]"),
       "mesh[1].pinion.inertia = [...]: must be an array of 3 numbers"},
      {"many_meshes", base() + many("[[mesh]]\n", 20000, ""), "mesh: 20001 entries: at most 10000 are accepted"},
      {"deep_nesting", "a = " + many("[", 50000, "") + many("]", 50000, ""), "exceeded maximum nested value depth"},
      {"shaft_count", with("[damping]", "[[countershaft]]\nlength = 0.1\ndiameter = 0.03\nmodel = \"rigid\"\n[damping]"),
       "countershaft: 1 [[countershaft]] given for 1 mesh: must be n - 1 = 0"},
      {"unknown_key", with("[damping]", "[damping]\nmodal_ratios = 0.02"),
       "damping.modal_ratios: unknown key (did you mean 'modal_ratio'?)"},
      {"duplicate_key", with("density = 7850.0", "density = 7850.0\ndensity = 7800.0"),
       "cannot redefine existing floating-point 'density'"},
      {"non_utf8", with("title = \"Single", "title = \"\xc3\x28Single"), "not valid TOML"},
      {"nul_bytes", std::string("title = \"a\0b\"\n", 14), "not valid TOML"},
      {"empty", "", "the scene is empty"},
      {"only_spaces", "  \n\t\n", "the scene is empty"},
      {"binary_junk", std::string("\x7f" "ELF\x02\x01\x01\0\0\0\0", 12), "not valid TOML"},
  };
}

int run(const std::string& arguments, std::string& output) {
  const auto r = gearvib::test::run_gearvib(arguments);
  output = r.output;
  return r.status;
}

TEST(HostileInput, EachExitsTwoWithOneLineNamingFileAndProblem) {
  const fs::path dir = fs::temp_directory_path() / "gearvib_hostile";
  fs::create_directories(dir);
  for (const auto& c : cases()) {
    const fs::path file = dir / (std::string(c.name) + ".toml");
    std::ofstream(file, std::ios::binary) << c.content;
    std::string output;
    EXPECT_EQ(run("modes " + file.string(), output), 2) << c.name << ": " << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << c.name << ": " << output;
    EXPECT_EQ(output.rfind("gearvib: error: " + file.string(), 0), 0u) << c.name << ": " << output;
    EXPECT_NE(output.find(c.expected), std::string::npos) << c.name << ": " << output;
  }
}

TEST(HostileInput, DirectoriesMissingAndOversizedFiles) {
  const fs::path dir = fs::temp_directory_path() / "gearvib_hostile";
  fs::create_directories(dir);
  std::string output;
  EXPECT_EQ(run("modes " + dir.string(), output), 2);
  EXPECT_NE(output.find("it is a directory"), std::string::npos) << output;
  EXPECT_EQ(run("modes " + (dir / "nope.toml").string(), output), 2);
  EXPECT_NE(output.find("no such file"), std::string::npos) << output;
  const fs::path big = dir / "big.toml";
  {
    std::ofstream out(big);
    out << base();
    for (int i = 0; i < 200000; ++i) out << "# padding line to make the scene absurdly large\n";
  }
  EXPECT_EQ(run("modes " + big.string(), output), 2);
  EXPECT_NE(output.find("more than the 4194304 that a scene may have"), std::string::npos) << output;
}

}  // namespace
