#include "gearvib/lumped/shape_vtu.hpp"

#include <cmath>

#include "gearvib/lumped/shape_svg.hpp"

namespace gearvib::io {

namespace {

/// A tube along +X from `start`, `length` long, radii `outer` and `inner` (0: solid, wedges at
/// the axis), `layers` cells along it and 32 around, appended to `g` as part `body`.
void add_cylinder(VtuGrid& g, const Eigen::Vector3d& start, double length, double outer, double inner, int layers, int body) {
  constexpr int kAround = 32;
  const bool solid = !(inner > 0.0);
  const long long first = static_cast<long long>(g.points.size());
  const long long per_station = solid ? kAround + 1 : 2 * kAround;  // outer ring, then the inner ring or the axis
  for (int a = 0; a <= layers; ++a) {
    const double x = start.x() + length * a / layers;
    for (const double r : {outer, inner}) {
      if (solid && r == inner) {
        g.points.push_back({x, start.y(), start.z()});
        break;
      }
      for (int k = 0; k < kAround; ++k) {
        const double phi = 2.0 * M_PI * k / kAround;
        g.points.push_back({x, start.y() + r * std::cos(phi), start.z() + r * std::sin(phi)});
      }
    }
  }
  const auto outer_at = [&](int a, int k) { return first + a * per_station + (k % kAround); };
  const auto inner_at = [&](int a, int k) { return first + a * per_station + kAround + (solid ? 0 : k % kAround); };
  for (int a = 0; a < layers; ++a)
    for (int k = 0; k < kAround; ++k) {
      if (solid)  // a VTK wedge's first triangle faces away from its second: the order turns the other way
        g.cells.push_back({inner_at(a, k), outer_at(a, k + 1), outer_at(a, k), inner_at(a + 1, k), outer_at(a + 1, k + 1),
                           outer_at(a + 1, k)});
      else
        g.cells.push_back({inner_at(a, k), outer_at(a, k), outer_at(a, k + 1), inner_at(a, k + 1), inner_at(a + 1, k),
                           outer_at(a + 1, k), outer_at(a + 1, k + 1), inner_at(a + 1, k + 1)});
      g.cell_body.push_back(body);
    }
}

/// Each point's part (train_outline()'s numbering), from the cells that use it.
std::vector<int> part_of_points(const VtuGrid& grid) {
  std::vector<int> part(grid.points.size(), -1);
  for (std::size_t c = 0; c < grid.cells.size(); ++c)
    for (const long long p : grid.cells[c]) part[static_cast<std::size_t>(p)] = grid.cell_body[c];
  return part;
}

}  // namespace

VtuGrid lumped_solids(const lumped::GearTrain& train) {
  VtuGrid g;
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const lumped::Body& body = train.bodies[b];
    add_cylinder(g, body.centre - Eigen::Vector3d(0.5 * body.face_width, 0, 0), body.face_width, body.outer_radius,
                 body.inner_radius, 1, static_cast<int>(b));
  }
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    const Eigen::Vector3d a = train.bodies[2 * i + 1].centre, b = train.bodies[2 * i + 2].centre;
    add_cylinder(g, a, b.x() - a.x(), train.shafts[i].outer_radius, train.shafts[i].inner_radius, 8,
                 static_cast<int>(train.bodies.size() + i));
  }
  return g;
}

std::vector<std::array<double, 3>> lumped_grid_displacement(const VtuGrid& grid, const lumped::GearTrain& train,
                                                            const lumped::System& system, const Eigen::VectorXd& full) {
  const std::vector<int> part = part_of_points(grid);
  std::vector<std::array<double, 3>> out;
  out.reserve(grid.points.size());
  for (std::size_t p = 0; p < grid.points.size(); ++p) {
    const Eigen::Vector3d x(grid.points[p][0], grid.points[p][1], grid.points[p][2]);
    const Eigen::Vector3d u = part[p] >= 0 ? lumped_displacement(train, system, full, part[p], x) : Eigen::Vector3d::Zero();
    out.push_back({u.x(), u.y(), u.z()});
  }
  return out;
}

}  // namespace gearvib::io
