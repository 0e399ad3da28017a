// Curved (isoparametric) P2 cells: the mid-edge nodes of Gmsh's second-order meshes, their
// order in a Tet10, the masses they give against the analytic solids, the FE integration on
// them, the faceting error they remove, and the refusals of folded or non-conforming cells.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gmsh.h>
#include <gtest/gtest.h>

#include "fem_test_support.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace gearvib {
namespace {

using test::steel;
using test::tube_mesh;

const std::string kScenes = std::string(GEARVIB_SOURCE_DIR) + "/scenes/";

/// Mass and inertia (about its own centroid, in the body's axes) of a solid or hollow cylinder.
fem::MassProperties analytic(const fem::Cylinder& c, double density) {
  fem::MassProperties p;
  const double ro2 = c.outer_radius * c.outer_radius, ri2 = c.inner_radius * c.inner_radius;
  p.mass = density * M_PI * (ro2 - ri2) * c.length;
  p.centroid = c.start + Eigen::Vector3d(0.5 * c.length, 0.0, 0.0);
  const double axial = 0.5 * p.mass * (ro2 + ri2);
  const double transverse = p.mass * (3.0 * (ro2 + ri2) + c.length * c.length) / 12.0;
  p.inertia = Eigen::Vector3d(axial, transverse, transverse).asDiagonal();
  return p;
}

/// The worst relative mass and inertia errors of a mesh's groups against the layout's solids.
std::pair<double, double> worst_errors(const fem::MeshData& mesh, const std::vector<fem::Cylinder>& solids) {
  double mass = 0.0, inertia = 0.0;
  for (const fem::Cylinder& c : solids) {
    const int g = mesh.group_index(c.group);
    EXPECT_GE(g, 0) << c.group;
    const fem::MassProperties exact = analytic(c, 7850.0);
    const fem::MassProperties p = fem::mass_properties(mesh, g, 7850.0, exact.centroid);
    mass = std::max(mass, std::abs(p.mass / exact.mass - 1.0));
    for (int a = 0; a < 3; ++a) inertia = std::max(inertia, std::abs(p.inertia(a, a) / exact.inertia(a, a) - 1.0));
  }
  return {mass, inertia};
}

// Heavy under the sanitizers (233 s there: it meshes n = 2 twice): the Release run keeps it.
TEST(CurvedMeshHeavy, GeneratedDiscsAndShaftsHaveTheAnalyticMassesTo1e4AndInertiasTo1e3) {
  for (const char* name : {"n1_spur_pair.toml", "n2_dual_mesh.toml"}) {
    lumped::Scene scene = io::read_scene(kScenes + name);
    scene.fem.shaft_ends = lumped::ShaftEnds::through;  // each shaft a whole cylinder of its own group
    const fem::Layout layout = fem::make_layout(scene, name);
    std::vector<fem::Cylinder> solids = layout.bodies;
    solids.insert(solids.end(), layout.shafts.begin(), layout.shafts.end());
    fem::MeshOptions options = fem::scene_mesh_options(scene, layout);
    ASSERT_EQ(options.order, 2);
    const fem::MeshData curved = fem::generate_mesh(layout, options);
    ASSERT_TRUE(curved.curved());
    options.order = 1;
    const fem::MeshData straight = fem::generate_mesh(layout, options);
    const auto [curved_mass, curved_inertia] = worst_errors(curved, solids);
    const auto [straight_mass, straight_inertia] = worst_errors(straight, solids);
    EXPECT_LT(curved_mass, 1e-4) << name;
    EXPECT_LT(curved_inertia, 1e-3) << name;
    // the same cells straight-sided: the faceting the curved cells remove
    EXPECT_GT(straight_mass, 1e-3) << name;
    EXPECT_GT(straight_mass, 30.0 * curved_mass) << name;
  }
}

TEST(CurvedMesh, TheFeModelIntegratesTheCurvedCellsAndKeepsItsRigidBodyModes) {
  // deal.II's MappingFEField against the mesh's own quadrature: the two integrate the same
  // second-order geometry by different rules and code.
  const fem::MeshData mesh = tube_mesh(0.1, 0.05, 0.03, 0.012, 12, 2);
  ASSERT_TRUE(mesh.curved());
  const double quadrature = fem::mass_properties(mesh, 0, 7850.0, Eigen::Vector3d::Zero()).mass;
  fem::SolveOptions o;
  o.modes = 4;
  const fem::Solution s = fem::solve(test::free_problem(mesh, 2, 5000.0), o);
  ASSERT_EQ(s.status, Status::success) << s.message;
  EXPECT_TRUE(s.curved);
  ASSERT_EQ(s.body_mass.size(), 1u);
  EXPECT_NEAR(s.body_mass[0], quadrature, 1e-10 * quadrature);
  EXPECT_NEAR(quadrature, 7850.0 * M_PI * (0.05 * 0.05 - 0.03 * 0.03) * 0.1, 1e-4 * quadrature);
  // the rigid-body motions lie in the isoparametric P2 space: K R = 0 to rounding
  EXPECT_EQ(s.n_rigid, 6);
  EXPECT_LT(s.rigid_residual, 1e-12);
}

/// The first bending frequency of a free-free tube (the lowest flexible mode, a pair) with P2 on
/// a ladder of sizes; with each the mesh's representative size. Its stiffness EI and its mass ρA
/// see the section's shape differently, so the faceting of straight-sided cells shows (the
/// torsional frequency c_s / 2L would not: for a polygonal tube the torsion constant and the
/// polar inertia shrink alike, and straight cells are within 3e-5 of it at every size).
std::vector<std::pair<double, double>> bending(bool curved, const std::vector<double>& sizes) {
  std::vector<std::pair<double, double>> out;
  for (double h : sizes) {
    fem::MeshData mesh = tube_mesh(0.3, 0.03, 0.02, h, 6, curved ? 2 : 1);
    EXPECT_EQ(mesh.curved(), curved);
    const double size = fem::representative_size(mesh);
    fem::SolveOptions o;
    o.modes = 2;
    const fem::Solution s = fem::solve(test::free_problem(std::move(mesh), 2, 1000.0), o);
    EXPECT_EQ(s.status, Status::success) << s.message;
    out.emplace_back(size, s.frequencies_hz(s.n_rigid));
  }
  return out;
}

// Heavy (four FE solves up to 60k coordinates): the sanitizer job leaves it to the Release run.
TEST(CurvedMeshHeavy, CurvedCellsTakeTheFacetingErrorOutOfABendingFrequency) {
  // The first bending pair of a free tube: straight cells move by 0.5 % between 12 and 8.5 mm
  // (the polygonal section's EI / ρA), curved ones by 100 times less.
  const std::vector<double> sizes{0.012, 0.0085};
  const auto curved = bending(true, sizes), straight = bending(false, sizes);
  std::printf("bending: curved %.6f %.6f Hz, straight %.6f %.6f Hz\n", curved[0].second, curved[1].second, straight[0].second,
              straight[1].second);
  const double step_curved = std::abs(curved[1].second / curved[0].second - 1.0);
  const double step_straight = std::abs(straight[1].second / straight[0].second - 1.0);
  EXPECT_GT(step_straight, 2e-3);
  EXPECT_LT(step_curved, 0.02 * step_straight);
  // both approach one limit: the straight run's gap to the curved one is its faceting error
  EXPECT_LT(std::abs(straight[1].second / curved[1].second - 1.0), 1.5 * step_straight + 1e-4);
}

/// The lowest torsional frequency of a free elastic sphere of radius a (Lamb 1882): the toroidal
/// modes of degree l satisfy (l − 1) j_l(ka) = ka j_{l+1}(ka), k = ω / c_s; l = 2 gives the
/// lowest mode of the sphere (ka = 2.5011, five-fold), by bisection on spherical Bessel functions.
double sphere_torsion_hz(double a, const lumped::Material& m) {
  const auto j = [](int n, double x) {
    double j0 = std::sin(x) / x, j1 = std::sin(x) / (x * x) - std::cos(x) / x;
    for (int k = 1; k < n; ++k) {
      const double next = (2 * k + 1) / x * j1 - j0;
      j0 = j1, j1 = next;
    }
    return n == 0 ? j0 : j1;
  };
  const auto f = [&](double x) { return j(2, x) - x * j(3, x); };
  double lo = 2.0, hi = 3.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0.0 ? hi : lo) = mid;
  }
  const double c_s = std::sqrt(m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio)) / m.density);
  return 0.5 * (lo + hi) * c_s / (2.0 * M_PI * a);
}

/// A ball of radius a meshed by Gmsh at uniform size h in curved tet10 (group "body").
fem::MeshData sphere_mesh(double a, double h) {
  const std::string path = (std::filesystem::temp_directory_path() / ("gearvib_sphere_" + std::to_string(::getpid()) + ".msh")).string();
  gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("sphere");
  const int ball = gmsh::model::occ::addSphere(0.0, 0.0, 0.0, a);
  gmsh::model::occ::synchronize();
  gmsh::model::addPhysicalGroup(3, {ball}, 1);
  gmsh::model::setPhysicalName(3, 1, "body");
  gmsh::option::setNumber("Mesh.MeshSizeMin", h);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::model::mesh::generate(3);
  gmsh::model::mesh::setOrder(2);
  gmsh::write(path);
  gmsh::finalize();
  fem::MeshData mesh = io::read_msh(path);
  std::filesystem::remove(path);
  return mesh;
}

// Heavy (six FE solves up to 21k coordinates): the sanitizer job leaves it to the Release run.
TEST(CurvedMeshHeavy, CurvedCellsRaiseTheP2OrderFrom2To4OnTheTorsionOfAFreeSphere) {
  // Lamb's torsional mode of a free steel ball (a = 50 mm): the mean eigenvalue of its five-fold
  // cluster against the closed form, on one mesh per size solved twice, with its mid-edge
  // nodes (curved) and without them (straight-sided P2 on the same vertices).
  const double a = 0.05, exact = sphere_torsion_hz(a, steel());
  EXPECT_NEAR(exact, 25292.92, 0.01);  // ka = 2.501133, c_s = 3176.9 m/s
  std::vector<double> sizes, curved, straight;
  for (const double h : {0.017, 0.0125, 0.0085}) {
    fem::MeshData mesh = sphere_mesh(a, h);
    ASSERT_TRUE(mesh.curved());
    sizes.push_back(fem::representative_size(mesh));
    for (const bool is_curved : {true, false}) {
      fem::MeshData m = mesh;
      if (!is_curved) m.mid_edge.clear();
      fem::SolveOptions o;
      o.modes = 12;  // the torsional and spheroidal quintets whole, and beyond
      const fem::Solution s = fem::solve(test::free_problem(std::move(m), 2, 20000.0), o);
      ASSERT_EQ(s.status, Status::success) << s.message;
      ASSERT_EQ(s.n_rigid, 6);
      ASSERT_GE(s.n_modes(), 12);
      const Eigen::VectorXd f = s.frequencies_hz.segment(6, 6);
      // the five torsional modes together, the spheroidal quintet 5.8 % above them
      EXPECT_LT(f(4) / f(0) - 1.0, 0.01) << "h = " << h;
      EXPECT_GT(f(5) / f(4) - 1.0, 0.03) << "h = " << h;
      const double mean = std::sqrt(f.head(5).array().square().mean());
      (is_curved ? curved : straight).push_back(mean / exact - 1.0);
    }
    std::printf("sphere torsion: h %.4f m, error curved %.3e, straight %.3e\n", sizes.back(), curved.back(), straight.back());
  }
  for (std::size_t i = 1; i < sizes.size(); ++i) {
    const double step = std::log(sizes[i - 1] / sizes[i]);
    const double p_curved = std::log(curved[i - 1] / curved[i]) / step;
    const double p_straight = std::log(straight[i - 1] / straight[i]) / step;
    std::printf("sphere torsion: observed order curved %.2f, straight %.2f\n", p_curved, p_straight);
    EXPECT_GE(p_curved, 3.0);
    EXPECT_GT(p_straight, 1.5);
    EXPECT_LT(p_straight, 2.5);
  }
  EXPECT_GT(curved.back(), 0.0);  // both from above: a conforming model is too stiff
  EXPECT_LT(curved.back(), 2e-4);
  EXPECT_GT(straight.back(), 20.0 * curved.back());
}

/// A single tetrahedron as MSH 4.1 text: Tet10 when `mid` has 6 points (in Gmsh's node order 4–9).
std::string one_cell(const std::vector<Eigen::Vector3d>& mid) {
  const Eigen::Vector3d corners[4] = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.01}};
  std::string text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"body\"\n$EndPhysicalNames\n"
                     "$Entities\n0 0 0 1\n1 0 0 0 0.01 0.01 0.01 1 1 0\n$EndEntities\n";
  const int n = 4 + static_cast<int>(mid.size());
  text += "$Nodes\n1 " + std::to_string(n) + " 1 " + std::to_string(n) + "\n3 1 0 " + std::to_string(n) + "\n";
  for (int k = 1; k <= n; ++k) text += std::to_string(k) + "\n";
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& x = k < 4 ? corners[k] : mid[static_cast<std::size_t>(k - 4)];
    char line[96];
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", x.x(), x.y(), x.z());
    text += line;
  }
  text += "$EndNodes\n$Elements\n1 1 1 1\n3 1 " + std::string(mid.empty() ? "4" : "11") + " 1\n1";
  for (int k = 1; k <= n; ++k) text += " " + std::to_string(k);
  return text + "\n$EndElements\n";
}

std::vector<Eigen::Vector3d> midpoints() {
  const Eigen::Vector3d c[4] = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.01}};
  // Gmsh's Tet10 edges: (0,1), (1,2), (2,0), (3,0), (3,2), (3,1)
  const int e[6][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 0}, {3, 2}, {3, 1}};
  std::vector<Eigen::Vector3d> m;
  for (const auto& p : e) m.push_back(0.5 * (c[p[0]] + c[p[1]]));
  return m;
}

TEST(CurvedMesh, ATet10KeepsEachMidEdgeNodeOnItsEdgeWhateverGmshsNodeOrder) {
  std::vector<Eigen::Vector3d> mid = midpoints();
  mid[4] += Eigen::Vector3d(0.0, 5e-4, 5e-4);  // node 8: on edge 2-3, bulged outward
  mid[5] += Eigen::Vector3d(5e-4, 0.0, 5e-4);  // node 9: on edge 1-3
  const fem::MeshData mesh = io::parse_msh(one_cell(mid), "tet10.msh");
  ASSERT_TRUE(mesh.curved());
  EXPECT_EQ(mesh.n_second_order_cells, 1);
  // deal.II's edge order (0,1), (1,2), (2,0), (0,3), (1,3), (2,3)
  EXPECT_LT((mesh.mid_edge[0][5] - mid[4]).norm(), 1e-15);
  EXPECT_LT((mesh.mid_edge[0][4] - mid[5]).norm(), 1e-15);
  EXPECT_LT((mesh.mid_edge[0][3] - mid[3]).norm(), 1e-15);
  // a bulged face adds volume: the cell's mass exceeds the straight one's
  const double straight = fem::signed_volume(mesh, 0);
  EXPECT_GT(fem::mass_properties(mesh, 0, 1.0, Eigen::Vector3d::Zero()).mass, 1.01 * straight);
  // with the mid-edge nodes at the midpoints the cell is straight, and its volume exact
  const fem::MeshData flat = io::parse_msh(one_cell(midpoints()), "tet10.msh");
  EXPECT_TRUE(fem::cell_is_straight(flat, 0));
  EXPECT_NEAR(fem::mass_properties(flat, 0, 1.0, Eigen::Vector3d::Zero()).mass, straight, 1e-18);
}

TEST(CurvedMesh, ACellFoldedByItsMidEdgeNodeIsRefusedByName) {
  std::vector<Eigen::Vector3d> mid = midpoints();
  mid[0] = Eigen::Vector3d(0.005, 0.009, 0.0);  // node 4, pulled across the cell past node 2's edge
  try {
    io::parse_msh(one_cell(mid), "folded.msh");
    FAIL() << "a folded Tet10 was read";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("folded.msh"), std::string::npos) << what;
    EXPECT_NE(what.find("inverted by their mid-edge nodes"), std::string::npos) << what;
    EXPECT_NE(what.find("cell 1 of physical volume 'body'"), std::string::npos) << what;
  }
}

TEST(CurvedMesh, CellsThatCurveASharedEdgeApartAreRefused) {
  fem::MeshData mesh;
  mesh.source = "split.msh";
  mesh.nodes = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.01}, {0, 0, -0.01}};
  mesh.cells = {{{0, 1, 2, 3}}, {{0, 2, 1, 4}}};
  mesh.cell_group = {0, 0};
  mesh.groups = {{1, "body"}};
  mesh.mid_edge.resize(2);
  for (int c = 0; c < 2; ++c)
    for (int e = 0; e < 6; ++e)
      mesh.mid_edge[static_cast<std::size_t>(c)][e] =
          0.5 * (mesh.nodes[static_cast<std::size_t>(mesh.cells[static_cast<std::size_t>(c)][fem::kCellEdges[e][0]])] +
                 mesh.nodes[static_cast<std::size_t>(mesh.cells[static_cast<std::size_t>(c)][fem::kCellEdges[e][1]])]);
  EXPECT_NO_THROW(fem::check_mesh(mesh));
  mesh.mid_edge[0][0] += Eigen::Vector3d(0.0, -2e-4, 0.0);  // edge 0-1 curved in the first cell only
  try {
    fem::check_mesh(mesh);
    FAIL() << "a non-conforming pair was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different mid-edge nodes"), std::string::npos) << e.what();
  }
}

TEST(CurvedMesh, AWrittenOrder2MeshIsTheCurvedOneAndReadsBackTheSame) {
  const lumped::Scene scene = io::read_scene(kScenes + "n1_spur_pair.toml");
  const fem::Layout layout = fem::make_layout(scene, "n1");
  fem::MeshOptions options = fem::scene_mesh_options(scene, layout);
  const auto path = (std::filesystem::temp_directory_path() / "gearvib_curved.msh").string();
  const fem::MeshData written = fem::write_mesh(layout, options, path);
  const fem::MeshData read = io::read_msh(path);
  ASSERT_TRUE(read.curved());
  ASSERT_EQ(read.n_cells(), written.n_cells());
  for (int g = 0; g < static_cast<int>(read.groups.size()); ++g)
    EXPECT_NEAR(fem::mass_properties(read, g, 1.0, Eigen::Vector3d::Zero()).mass,
                fem::mass_properties(written, g, 1.0, Eigen::Vector3d::Zero()).mass, 1e-12);
  // and with straight edges (the CalculiX benchmark's tet10): the straight-sided volumes
  options.straight_edges = true;
  fem::write_mesh(layout, options, path);
  const fem::MeshData flat = io::read_msh(path);
  for (int c = 0; c < flat.n_cells(); c += 97) EXPECT_TRUE(fem::cell_is_straight(flat, c)) << c;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace gearvib
