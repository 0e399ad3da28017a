// Mesh files: our reader's checks (header, groups, element types, orientation), a round trip
// through Gmsh, and the groups a scene needs. Every message names the file.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace gearvib::test {
namespace {

/// Two tetrahedra in MSH 2.2, one per body of a single spur pair.
std::string two_tets(const std::string& names = "3 1 \"pinion_1\"\n3 2 \"gear_1\"\n",
                     const std::string& elements = "1 4 2 1 1 1 2 3 4\n2 4 2 2 2 5 6 7 8\n") {
  int n_names = 0, n_elements = 0;
  for (char c : names) n_names += c == '\n';
  for (char c : elements) n_elements += c == '\n';
  return "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n" + std::to_string(n_names) + "\n" + names +
         "$EndPhysicalNames\n$Nodes\n8\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n"
         "5 0 0 2\n6 1 0 2\n7 0 1 2\n8 0 0 3\n$EndNodes\n$Elements\n" +
         std::to_string(n_elements) + "\n" + elements + "$EndElements\n";
}

std::string error_of(const std::string& text) {
  try {
    io::parse_msh(text, "bad.msh");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(MeshFile, ReadsAValidMsh2File) {
  const fem::MeshData mesh = io::parse_msh(two_tets(), "good.msh");
  EXPECT_EQ(mesh.n_cells(), 2);
  EXPECT_EQ(mesh.n_nodes(), 8);
  ASSERT_EQ(mesh.groups.size(), 2u);
  EXPECT_EQ(mesh.groups[mesh.cell_group[1]].name, "gear_1");
  EXPECT_NEAR(fem::signed_volume(mesh, 0), 1.0 / 6.0, 1e-15);
  EXPECT_EQ(fem::n_connected_pieces(mesh), 2);
}

TEST(MeshFile, RejectsBadFilesWithAMessageThatNamesTheFile) {
  std::string binary = two_tets();
  binary.replace(binary.find("2.2 0 8"), 7, "2.2 1 8");
  EXPECT_EQ(error_of(binary), "bad.msh:2: binary MSH files are not read: write it as ASCII (Gmsh: "
                              "Mesh.Binary = 0, or gmsh FILE -save -format msh41)");
  std::string version = two_tets();
  version.replace(version.find("2.2 0 8"), 7, "3.0 0 8");
  EXPECT_EQ(error_of(version), "bad.msh:2: MSH version 3.0 is not read: write MSH 4.1 or 2.2 (ASCII)");
  EXPECT_EQ(error_of("solid cube\nfacet normal 0 0 1\n"),
            "bad.msh:1: not a Gmsh mesh file: it must begin with $MeshFormat (found 'solid')");
  EXPECT_EQ(error_of(""), "bad.msh: the mesh file is empty");
  const std::string full = two_tets();
  EXPECT_EQ(error_of(full.substr(0, full.find("5 0 0 2"))),
            "bad.msh:15: the file ends where a node tag should follow (truncated?)");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n3 2 \"gear_1\"\n", "1 4 2 1 1 1 2 4 3\n2 4 2 2 2 5 6 7 8\n")),
            "bad.msh: 1 inverted and 0 degenerate tetrahedra (negative or zero volume), the first "
            "is cell 1 of physical volume 'pinion_1'");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n3 2 \"gear_1\"\n", "1 4 2 1 1 1 2 3 3\n")),
            "bad.msh: 0 inverted and 1 degenerate tetrahedra (negative or zero volume), the first "
            "is cell 1 of physical volume 'pinion_1'");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n", "1 5 2 1 1 1 2 3 4 5 6 7 8\n")),
            "bad.msh:21: a volume element of type 5 (hexahedron): only tetrahedra (types 4 and 11) are supported");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n", "1 4 2 0 1 1 2 3 4\n")),
            "bad.msh:21: a volume element without a physical volume: put every volume in the "
            "physical group of its body");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n", "1 4 2 7 1 1 2 3 4\n")),
            "bad.msh:21: physical volume 7 has no name in $PhysicalNames: name each body's volume "
            "(pinion_1, gear_1, countershaft_1, …)");
  EXPECT_EQ(error_of(two_tets("3 1 \"pinion_1\"\n", "1 4 2 1 1 1 2 3 9\n")),
            "bad.msh:21: an element refers to node 9, which $Nodes does not define");
  EXPECT_EQ(error_of(two_tets("3 1 \"body\"\n3 2 \"body\"\n")),
            "bad.msh:7: physical volume name 'body' is given to tags 1 and 2");
}

const char* kPair =
    "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n"
    "[engine]\ninertia = 0.05\ntorsional_stiffness = 2.0e3\n"
    "[load]\ninertia = 0.2\ntorsional_stiffness = 2.0e3\n"
    "[[mesh]]\nrotation = \"cw\"\npressure_angle = 20.0\nstiffness = 4.0e8\n"
    "  [mesh.pinion]\n  teeth = 30\n  pitch_radius = 0.045\n  face_width = 0.02\n"
    "  [mesh.gear]\n  teeth = 45\n  pitch_radius = 0.0675\n  face_width = 0.02\n";

std::string problem_error(const std::string& mesh_text) {
  const lumped::Scene scene = io::parse_scene(kPair, "pair.toml");
  try {
    fem::make_problem(scene, io::parse_msh(mesh_text, "bad.msh"), "pair.toml");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Replays every input in tests/fem/msh_regressions/ (seeds and crashers of scripts/fuzz.sh msh):
// each is read or refused with a one-line InputError naming the source, and a mesh that is read
// gives its statistics and pieces without a crash.
TEST(MeshFile, EveryFuzzRegressionIsReadOrRefusedInOneLine) {
  const auto dir = std::filesystem::path(GEARVIB_SOURCE_DIR) / "tests/fem/msh_regressions";
  int count = 0, accepted = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    ++count;
    try {
      const fem::MeshData mesh = io::parse_msh(text.str(), "fuzz.msh");
      fem::check_mesh(mesh);
      fem::mesh_statistics(mesh);
      fem::n_connected_pieces(mesh);
      ++accepted;
    } catch (const io::InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << entry.path() << ": " << message;
      EXPECT_EQ(message.rfind("fuzz.msh", 0), 0u) << entry.path() << ": " << message;
    }
  }
  EXPECT_GE(count, 3);
  EXPECT_GE(accepted, 3) << "the three seeds (MSH 2.2, MSH 4.1, CRLF with tag 2^31 - 1) are valid";
}

TEST(MeshFile, ASceneNeedsEveryBodyItsMeshAndNothingElse) {
  // two unit tetrahedra named right, but nowhere near the scene's discs
  EXPECT_EQ(problem_error(two_tets()).rfind("bad.msh: physical volume 'pinion_1' reaches 1 m from its axis, where the scene "
                                            "pair.toml has its outer radius at 0.045 m", 0), 0u);
  EXPECT_EQ(problem_error(two_tets("3 1 \"pinion_1\"\n", "1 4 2 1 1 1 2 3 4\n")),
            "bad.msh: no physical volume 'gear_1': the scene pair.toml needs pinion_1, gear_1");
  EXPECT_EQ(problem_error(two_tets("3 1 \"pinion_1\"\n3 2 \"gear_1\"\n", "1 4 2 1 1 1 2 3 4\n")),
            "bad.msh: physical volume 'gear_1' has no elements");
  EXPECT_EQ(problem_error(two_tets("3 1 \"pinion_1\"\n3 2 \"hub_7\"\n")),
            "bad.msh: physical volume 'hub_7' is not a body of the scene pair.toml, which has: "
            "pinion_1, gear_1");
}

TEST(MeshFile, AMeshOfAnotherSceneOrInMillimetresIsRefusedByName) {
  const lumped::Scene scene = io::parse_scene(kPair, "pair.toml");
  fem::MeshOptions options;
  options.element_size = 0.01;
  options.curvature_elements = 12;
  const fem::MeshData mesh = fem::generate_mesh(fem::make_layout(scene, "pair.toml"), options);
  const auto error = [&](const lumped::Scene& s, const fem::MeshData& m) -> std::string {
    try {
      fem::make_problem(s, m, "pair.toml");
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_EQ(error(scene, mesh), "(accepted)");
  // the pinion made 5 mm larger in the scene after the mesh was written: a stale mesh
  std::string larger = kPair;
  larger.replace(larger.find("pitch_radius = 0.045"), 20, "pitch_radius = 0.050");
  const std::string stale = error(io::parse_scene(larger, "pair.toml"), mesh);
  EXPECT_NE(stale.find("physical volume 'pinion_1' reaches 0.045 m from its axis, where the scene pair.toml has its outer "
                       "radius at 0.05 m"), std::string::npos) << stale;
  // the same mesh written in millimetres
  fem::MeshData mm = mesh;
  for (auto& x : mm.nodes) x *= 1000.0;
  EXPECT_NE(error(scene, mm).find("the mesh looks like millimetres"), std::string::npos) << error(scene, mm);
  // the pinion's cells twice, on copies of their nodes: two coincident pieces that share nothing
  fem::MeshData twice = mesh;
  const int pinion = twice.group_index("pinion_1");
  std::vector<int> copy(twice.nodes.size(), -1);
  for (int c = 0; c < mesh.n_cells(); ++c) {
    if (mesh.cell_group[static_cast<std::size_t>(c)] != pinion) continue;
    std::array<int, 4> cell = mesh.cells[static_cast<std::size_t>(c)];
    for (int& n : cell) {
      if (copy[static_cast<std::size_t>(n)] < 0) {
        copy[static_cast<std::size_t>(n)] = static_cast<int>(twice.nodes.size());
        twice.nodes.push_back(mesh.nodes[static_cast<std::size_t>(n)]);
      }
      n = copy[static_cast<std::size_t>(n)];
    }
    twice.cells.push_back(cell);
    twice.cell_group.push_back(pinion);
  }
  EXPECT_NE(error(scene, twice).find("physical volume 'pinion_1' is 2 pieces that share no node"), std::string::npos)
      << error(scene, twice);
  // the gear moved off its axis by 2 mm
  fem::MeshData moved = mesh;
  const int gear = moved.group_index("gear_1");
  std::vector<char> shifted(moved.nodes.size(), 0);
  for (int c = 0; c < moved.n_cells(); ++c)
    if (moved.cell_group[static_cast<std::size_t>(c)] == gear)
      for (int n : moved.cells[static_cast<std::size_t>(c)])
        if (!shifted[static_cast<std::size_t>(n)]++) moved.nodes[static_cast<std::size_t>(n)].z() += 0.002;
  EXPECT_NE(error(scene, moved).find("physical volume 'gear_1' reaches"), std::string::npos) << error(scene, moved);
}

TEST(MeshFile, AGeneratedMeshRoundTripsThroughMsh41WithItsPhysicalVolumes) {
  const lumped::Scene scene = io::parse_scene(kPair, "pair.toml");
  const fem::Layout layout = fem::make_layout(scene, "pair.toml");
  fem::MeshOptions options;
  options.element_size = 0.01;
  options.curvature_elements = 12;
  const auto path = (std::filesystem::temp_directory_path() / "gearvib_pair.msh").string();
  fem::write_mesh(layout, options, path);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::getline(in, header);
  EXPECT_EQ(header, "4.1 0 8");
  const fem::MeshData read = io::read_msh(path);
  const fem::MeshData generated = fem::generate_mesh(layout, options);
  EXPECT_EQ(read.n_cells(), generated.n_cells());
  ASSERT_GE(read.group_index("pinion_1"), 0);
  ASSERT_GE(read.group_index("gear_1"), 0);
  // The discs' volumes: π r² b less the faceting of straight-sided cells.
  for (const auto& [name, r] : {std::pair{"pinion_1", 0.045}, std::pair{"gear_1", 0.0675}}) {
    const fem::MassProperties p = fem::mass_properties(read, read.group_index(name), 1.0, Eigen::Vector3d::Zero());
    const double exact = M_PI * r * r * 0.02;
    EXPECT_LT(p.mass, exact);
    EXPECT_GT(p.mass, 0.97 * exact) << name;
  }
  std::filesystem::remove(path);
}

TEST(MeshFile, TheCostEstimateIsALowerBoundOfTheGeneratedMesh) {
  const lumped::Scene scene = io::parse_scene(kPair, "pair.toml");
  const fem::Layout layout = fem::make_layout(scene, "pair.toml");
  EXPECT_NEAR(layout.volume(), M_PI * (0.045 * 0.045 + 0.0675 * 0.0675) * 0.02, 1e-12);
  for (double h : {0.01, 0.007, 0.005}) {
    fem::MeshOptions options;
    options.element_size = h;
    const fem::MeshData mesh = fem::generate_mesh(layout, options);
    const fem::MeshCost cost = fem::estimate_mesh_cost(layout, h, 2);
    EXPECT_LE(cost.cells, mesh.n_cells()) << "h = " << h;
    EXPECT_GT(cost.cells, 0.3 * mesh.n_cells()) << "h = " << h;  // and not uselessly low
    EXPECT_NO_THROW(fem::check_mesh_fits(layout, h, 2, "pair.toml"));
  }
  EXPECT_LT(fem::estimate_mesh_cost(layout, 0.01, 1).peak_bytes, fem::estimate_mesh_cost(layout, 0.01, 2).peak_bytes);
  try {
    fem::check_mesh_fits(layout, 1e-5, 2, "pair.toml");
    ADD_FAILURE() << "a 10 micrometre mesh was accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("pair.toml: element size 1e-05 m", 0), 0u) << e.what();
  }
}

/// The corner nodes of `layout` in `mesh` (at a shaft's radius about its axis, on a face or the
/// mid-plane of one of its discs) and the mean edge length of the cells that touch them.
std::pair<int, double> corner_nodes_and_edge(const fem::MeshData& mesh, const fem::Layout& layout) {
  const auto on_corner = [&](const Eigen::Vector3d& x) {
    for (std::size_t i = 0; i < layout.shafts.size(); ++i) {
      const fem::Cylinder& s = layout.shafts[i];
      if (std::abs(std::hypot(x.y() - s.start.y(), x.z() - s.start.z()) - s.outer_radius) > 1e-6) continue;
      for (const std::size_t b : {2 * i + 1, 2 * i + 2}) {
        const fem::Cylinder& disc = layout.bodies[b];
        for (const double face : {disc.start.x(), disc.start.x() + 0.5 * disc.length, disc.start.x() + disc.length})
          if (std::abs(x.x() - face) < 1e-6) return true;
      }
    }
    return false;
  };
  std::vector<bool> corner(mesh.nodes.size());
  int nodes = 0;
  for (std::size_t k = 0; k < mesh.nodes.size(); ++k) nodes += (corner[k] = on_corner(mesh.nodes[k])) ? 1 : 0;
  double sum = 0.0;
  int edges = 0;
  for (const auto& cell : mesh.cells) {
    bool touches = false;
    for (const int v : cell) touches = touches || corner[static_cast<std::size_t>(v)];
    if (!touches) continue;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b, ++edges)
        sum += (mesh.nodes[static_cast<std::size_t>(cell[a])] - mesh.nodes[static_cast<std::size_t>(cell[b])]).norm();
  }
  return {nodes, edges > 0 ? sum / edges : 0.0};
}

TEST(MeshFile, CornerRefinementGradesTheShaftDiscCornersAndNothingElse) {
  const std::string n2 = std::string(GEARVIB_SOURCE_DIR) + "/scenes/n2_dual_mesh.toml";
  const fem::Layout layout = fem::make_layout(io::read_scene(n2), n2);
  ASSERT_EQ(layout.shafts.size(), 1u);
  fem::MeshOptions options;
  options.element_size = 0.02;
  options.corner_refinement = 1.0;
  const fem::MeshData plain = fem::generate_mesh(layout, options);
  options.corner_refinement = 0.25;
  const fem::MeshData graded = fem::generate_mesh(layout, options);
  const auto [plain_nodes, plain_edge] = corner_nodes_and_edge(plain, layout);
  const auto [graded_nodes, graded_edge] = corner_nodes_and_edge(graded, layout);
  // Six corner circles of r = 40 mm: without grading the curvature sizing's 24 nodes on each
  // (10.5 mm apart); graded, 0.25 h = 5 mm apart, and the cells there that small.
  EXPECT_EQ(plain_nodes, 6 * 24);
  EXPECT_GE(graded_nodes, 6 * 45);
  EXPECT_LE(graded_nodes, 6 * 60);
  EXPECT_GT(plain_edge, 0.5 * options.element_size);
  EXPECT_LT(graded_edge, 1.5 * 0.25 * options.element_size);
  // Small cells only near the corners: the mesh grows by a few times, not by (1 / 0.25)^3 = 64.
  EXPECT_LT(graded.n_cells(), 3 * plain.n_cells());
  EXPECT_GT(graded.n_cells(), plain.n_cells());

  // A scene without counter-shafts has no corner: its mesh is the same node for node.
  const lumped::Scene pair = io::parse_scene(kPair, "pair.toml");
  const fem::Layout pair_layout = fem::make_layout(pair, "pair.toml");
  options.element_size = 0.01;
  options.corner_refinement = 1.0;
  const fem::MeshData a = fem::generate_mesh(pair_layout, options);
  options.corner_refinement = 0.25;
  const fem::MeshData b = fem::generate_mesh(pair_layout, options);
  ASSERT_EQ(a.n_nodes(), b.n_nodes());
  ASSERT_EQ(a.n_cells(), b.n_cells());
  for (int k = 0; k < a.n_nodes(); ++k) EXPECT_EQ(a.nodes[static_cast<std::size_t>(k)], b.nodes[static_cast<std::size_t>(k)]);

  options.corner_refinement = 0.0;
  try {
    fem::generate_mesh(pair_layout, options);
    ADD_FAILURE() << "a corner refinement of 0 was accepted";
  } catch (const io::InputError& e) {
    EXPECT_STREQ(e.what(), "corner refinement 0: must lie in (0, 1]");
  }
}

TEST(MeshFile, TheGeneratorRefusesScenesThatCannotBeSolids) {
  const std::string with_mass = std::string(kPair) + "  mass = 2.0\n";
  try {
    fem::make_layout(io::parse_scene(with_mass, "pair.toml"), "pair.toml");
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "pair.toml: mesh[1].gear.mass: the FE model takes a body's mass and inertia from its "
              "solid; remove the key or give the body's shape (outer_radius, bore_radius, material.density)");
  }
}

}  // namespace
}  // namespace gearvib::test
