// Mode-shape pictures: the lumped bodies' outlines move rigidly with their coordinates, a
// counter-shaft blends its end bodies' motions, and the picture holds every wire twice (at
// rest and displaced) in both views with its legend.
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/shape_svg.hpp"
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

}  // namespace
}  // namespace gearvib::test
