// Mode-shape pictures: the lumped bodies' outlines move rigidly with their coordinates, a
// counter-shaft blends its end bodies' motions, and the picture holds every wire twice (at
// rest and displaced) in both views with its legend.
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/shape_svg.hpp"
#include "gearvib/lumped/shape_vtu.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace gearvib::test {
namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ShapeSvg, LumpedOutlinesMoveRigidlyWithTheirBodyAndShaftsBlendTheirEnds) {
  const lumped::GearTrain train = lumped::make_gear_train(generic_scene(2));
  const lumped::System system = lumped::assemble(train);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(system.n_full_dofs());
  // gear1 (body 1): a translation and a rotation; pinion2 (body 2) still
  const int g = system.body_offset[1];
  const Eigen::Vector3d u(1e-3, -2e-3, 0.5e-3), theta(0.01, -0.02, 0.03);
  full.segment<3>(g) = u;
  full.segment<3>(g + 3) = theta;
  const auto wires = io::lumped_wires(train, system, full);
  int shaft_wires = 0;
  for (const io::Wire& w : wires) {
    ASSERT_EQ(w.points.size(), w.displacement.size());
    for (std::size_t k = 0; k < w.points.size(); ++k) {
      const Eigen::Vector3d rigid = u + theta.cross(w.points[k] - train.bodies[1].centre);
      if (w.colour == 1) {
        EXPECT_LT((w.displacement[k] - rigid).norm(), 1e-15);
      } else if (w.colour == 4) {  // countershaft1: gear1's motion at its start, pinion2's (none) at its end
        const double s = (w.points[k].x() - train.bodies[1].centre.x()) / (train.bodies[2].centre.x() - train.bodies[1].centre.x());
        EXPECT_LT((w.displacement[k] - (1.0 - s) * rigid).norm(), 1e-15);
      } else {
        EXPECT_EQ(w.displacement[k].norm(), 0.0);
      }
    }
    shaft_wires += w.colour == 4;
  }
  EXPECT_EQ(shaft_wires, 2 + 8);  // a solid shaft: its two end circles and 8 generators
}

TEST(ShapeSvg, ThePictureDrawsEveryWireAtRestAndDisplacedInBothViews) {
  const lumped::GearTrain train = lumped::make_gear_train(generic_scene(1));
  const lumped::System system = lumped::assemble(train);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(system.n_full_dofs());
  full(system.body_offset[0] + 1) = 1.0;
  io::ShapeRow row{"lumped <mode>", io::lumped_wires(train, system, full), {{0, "pinion1"}, {1, "gear1"}}};
  const std::string svg = io::shape_svg("mode 7 & more", {"a note"}, {row, row});
  EXPECT_EQ(count(svg, "<polyline"), static_cast<int>(2 * 2 * 2 * row.wires.size()));
  EXPECT_EQ(count(svg, ">pinion1</text>"), 2);
  EXPECT_EQ(count(svg, "lumped &lt;mode&gt;"), 2);
  EXPECT_EQ(count(svg, "mode 7 &amp; more"), 1);
  EXPECT_EQ(count(svg, "end view"), 2);
  // a still row draws its displaced wires on top of the ones at rest
  io::ShapeRow still{"still", io::lumped_wires(train, system, Eigen::VectorXd::Zero(system.n_full_dofs())), {}};
  EXPECT_EQ(count(io::shape_svg("t", {}, {still}), "<polyline"), static_cast<int>(2 * 2 * still.wires.size()));
}

/// Signed volume of a VTK hexahedron (6 tetrahedra about its 0-6 diagonal) or wedge (3).
double cell_volume(const io::VtuGrid& g, const std::vector<long long>& c) {
  const auto p = [&](int k) {
    const auto& a = g.points[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])];
    return Eigen::Vector3d(a[0], a[1], a[2]);
  };
  const auto tet = [&](int a, int b, int d, int e) { return (p(b) - p(a)).cross(p(d) - p(a)).dot(p(e) - p(a)) / 6.0; };
  if (c.size() == 8) return tet(0, 1, 2, 6) + tet(0, 2, 3, 6) + tet(0, 3, 7, 6) + tet(0, 7, 4, 6) + tet(0, 4, 5, 6) + tet(0, 5, 1, 6);
  return -(tet(0, 1, 2, 5) + tet(0, 1, 5, 4) + tet(0, 4, 5, 3));  // a VTK wedge's first triangle faces away from the second
}

TEST(ShapeVtu, EveryBodyIsADiscOfItsOwnVolumeAndMovesAsItsLumpedCoordinates) {
  const lumped::GearTrain train = lumped::make_gear_train(generic_scene(2));
  const lumped::System system = lumped::assemble(train);
  const io::VtuGrid g = io::lumped_solids(train);
  ASSERT_EQ(g.cells.size(), g.cell_body.size());
  // each part's volume: the 32-gon annulus times its length (every cell positive: ParaView's orientation)
  const std::size_t parts = train.bodies.size() + train.shafts.size();
  std::vector<double> volume(parts, 0.0);
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    const double v = cell_volume(g, g.cells[c]);
    EXPECT_GT(v, 0.0) << "cell " << c;
    volume[static_cast<std::size_t>(g.cell_body[c])] += v;
  }
  const double polygon = 0.5 * 32 * std::sin(2 * M_PI / 32);  // area of the 32-gon of unit radius
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const lumped::Body& d = train.bodies[b];
    EXPECT_NEAR(volume[b], polygon * (d.outer_radius * d.outer_radius - d.inner_radius * d.inner_radius) * d.face_width,
                1e-12 * volume[b])
        << d.name;
  }
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    const lumped::Shaft& s = train.shafts[i];
    const double length = train.bodies[2 * i + 2].centre.x() - train.bodies[2 * i + 1].centre.x();
    EXPECT_NEAR(volume[train.bodies.size() + i], polygon * (s.outer_radius * s.outer_radius - s.inner_radius * s.inner_radius) * length,
                1e-12 * length);
  }
  // gear1 moved alone: its points take u + theta x r, pinion1's none
  Eigen::VectorXd full = Eigen::VectorXd::Zero(system.n_full_dofs());
  const int o = system.body_offset[1];
  const Eigen::Vector3d u(1e-3, -2e-3, 0.5e-3), theta(0.01, -0.02, 0.03);
  full.segment<3>(o) = u;
  full.segment<3>(o + 3) = theta;
  const auto d = io::lumped_grid_displacement(g, train, system, full);
  ASSERT_EQ(d.size(), g.points.size());
  int checked = 0;
  for (std::size_t c = 0; c < g.cells.size(); ++c)
    for (const long long k : g.cells[c]) {
      const auto& x = g.points[static_cast<std::size_t>(k)];
      const Eigen::Vector3d moved(d[static_cast<std::size_t>(k)][0], d[static_cast<std::size_t>(k)][1], d[static_cast<std::size_t>(k)][2]);
      if (g.cell_body[c] == 1) {
        EXPECT_LT((moved - (u + theta.cross(Eigen::Vector3d(x[0], x[1], x[2]) - train.bodies[1].centre))).norm(), 1e-15);
        ++checked;
      } else if (g.cell_body[c] == 0) {
        EXPECT_EQ(moved.norm(), 0.0);
      }
    }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace gearvib::test
