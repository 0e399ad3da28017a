// Rigid bodies on the lumped model's springs: the FE model of a very stiff spur pair against the
// lumped model of the same springs and the same (FE-measured) masses and inertias.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/core/format.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::test {
namespace {

/// A helical pair on bearings with tilt stiffness, so that only the rolling mode is rigid.
std::string stiff_pair(double youngs_modulus, const char* surface) {
  return "[material]\nyoungs_modulus = " + io::format_number(youngs_modulus) +
         "\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[engine]\ninertia = 0.05\ntorsional_stiffness = 2.0e3\n"
         "[load]\ninertia = 0.2\ntorsional_stiffness = 2.0e3\n"
         "[fem]\norder = 1\nelement_size = 0.012\ncurvature_elements = 16\ncoupling_surface = \"" +
         surface + "\"\n"
         "[[mesh]]\nrotation = \"cw\"\npressure_angle = 20.0\nhelix_angle = 15.0\nstiffness = 4.0e8\n"
         "  [mesh.pinion]\n  teeth = 30\n  pitch_radius = 0.045\n  face_width = 0.02\n"
         "  bearing = { x = 1.0e8, y = 5.0e8, z = 3.0e8, tilt = [2.0e5, 3.0e5] }\n"
         "  [mesh.gear]\n  teeth = 45\n  pitch_radius = 0.0675\n  face_width = 0.02\n"
         "  bore_radius = 0.015\n"
         "  bearing = { x = 2.0e8, y = 4.0e8, z = 6.0e8, tilt = [5.0e5, 1.0e5] }\n";
}

struct Pair {
  fem::Solution fe;
  lumped::ModalResult lumped;
  lumped::System system;
};

Pair solve_pair(const char* surface) {
  const lumped::Scene scene = io::parse_scene(stiff_pair(2.06e15, surface), "stiff_pair.toml");
  fem::MeshData mesh = fem::scene_mesh(scene, "stiff_pair.toml");
  // The lumped model gets the masses and inertias of the meshed (faceted) solids.
  lumped::Scene lumped_scene = scene;
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  for (int b = 0; b < 2; ++b) {
    const fem::MassProperties p =
        fem::mass_properties(mesh, mesh.group_index(fem::body_group_name(b)), 7850.0, train.bodies[b].centre);
    EXPECT_LT((p.centroid - train.bodies[b].centre).norm(), 1e-3 * train.bodies[b].pitch_radius);
    lumped::GearBody& body = b == 0 ? lumped_scene.meshes[0].pinion : lumped_scene.meshes[0].gear;
    body.mass = p.mass;
    body.inertia = std::array<double, 3>{{p.inertia(0, 0), p.inertia(1, 1), p.inertia(2, 2)}};
    EXPECT_NEAR(p.mass, train.bodies[b].mass, 0.02 * train.bodies[b].mass);  // faceting only
  }
  Pair r;
  r.system = lumped::assemble(lumped::make_gear_train(lumped_scene));
  r.lumped = lumped::solve_modes(r.system);
  fem::SolveOptions o;
  o.modes = r.lumped.n_modes() - r.lumped.n_rigid;
  r.fe = fem::solve(fem::make_problem(scene, std::move(mesh), "stiff_pair.toml"), o);
  return r;
}

TEST(FemLayout, AGroupIsNamedInSentencesAsTheLumpedModelNamesItsBody) {
  EXPECT_EQ(fem::group_label(fem::body_group_name(2)), "pinion2");
  EXPECT_EQ(fem::group_label(fem::body_group_name(1)), "gear1");
  EXPECT_EQ(fem::group_label(fem::shaft_group_name(0)), "countershaft1");
  // a mesh file's own names stay as they are
  for (const char* own : {"hub", "pinion_", "gear_1a", "pinion2"}) EXPECT_EQ(fem::group_label(own), own);
}

TEST(FemSprings, AVeryStiffPairOnTheLumpedSpringsHasTheLumpedFrequenciesAndShapes) {
  const Pair r = solve_pair("rim");
  ASSERT_EQ(r.fe.status, gearvib::Status::success) << r.fe.message;
  ASSERT_EQ(r.lumped.n_rigid, 1);
  EXPECT_EQ(r.fe.n_rigid, 1);
  ASSERT_EQ(r.fe.coordinates.size(), r.system.full_coordinates.size());
  for (std::size_t k = 0; k < r.fe.coordinates.size(); ++k)
    EXPECT_EQ(r.fe.coordinates[k].label, r.system.full_coordinates[k].label);
  const Eigen::MatrixXd lumped_shapes = lumped::expand(r.system, r.lumped.shapes);
  for (int m = r.lumped.n_rigid; m < r.lumped.n_modes(); ++m) {
    const double f = r.lumped.frequencies_hz(m);
    EXPECT_NEAR(r.fe.frequencies_hz(m), f, 1e-3 * f) << "mode " << m + 1;
    const double mac = compare::mac(r.fe.fitted.col(m), lumped_shapes.col(m))(0, 0);
    EXPECT_GT(mac, 0.999) << "mode " << m + 1 << " at " << f << " Hz";
  }
}

TEST(FemSprings, EveryCouplingSurfaceCarriesTheSameRigidBodies) {
  for (const char* surface : {"bore", "body", "split"}) {
    // The pinion has no bore: the bore coupling is refused for it with a message.
    if (std::string(surface) == "bore") {
      const lumped::Scene scene = io::parse_scene(stiff_pair(2.06e15, surface), "stiff_pair.toml");
      try {
        fem::solve(fem::make_problem(scene, fem::scene_mesh(scene, "stiff_pair.toml"), "stiff_pair.toml"), {});
        ADD_FAILURE() << "a bore coupling on a solid disc was accepted";
      } catch (const io::InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "stiff_pair.toml: fem.coupling_surface = \"bore\": body 'pinion_1' is a solid disc, it has no bore: "
                  "use \"split\" (a hub zone), \"rim\" or \"body\"");
        EXPECT_EQ(e.key_path(), "fem.coupling_surface");
      }
      continue;
    }
    const Pair r = solve_pair(surface);
    ASSERT_EQ(r.fe.status, gearvib::Status::success) << r.fe.message;
    for (int m = r.lumped.n_rigid; m < r.lumped.n_modes(); ++m)
      EXPECT_NEAR(r.fe.frequencies_hz(m), r.lumped.frequencies_hz(m), 1e-3 * r.lumped.frequencies_hz(m)) << surface;
  }
}

}  // namespace
}  // namespace gearvib::test
