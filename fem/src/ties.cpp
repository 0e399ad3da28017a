// The RBE2 ties of the reference nodes (ties.hpp).
#include "ties.hpp"

#include <Eigen/Eigenvalues>
#include <deal.II/base/tensor.h>

#include "gearvib/core/error.hpp"

namespace gearvib::fem {

std::vector<const ReferenceNode*> tied_nodes(const Problem& problem) {
  std::vector<const ReferenceNode*> nodes;
  for (const auto& r : problem.references) nodes.push_back(&r);
  for (const auto& r : problem.teeth_nodes) nodes.push_back(&r);
  return nodes;
}

std::optional<RadialFace> radial_face(const dealii::DoFHandler<3>::active_cell_iterator& cell, unsigned f, const ReferenceNode& ref) {
  using namespace dealii;
  if (!cell->face(f)->at_boundary() && static_cast<int>(cell->neighbor(f)->material_id()) == ref.group) return std::nullopt;
  const auto face = cell->face(f);
  const Tensor<1, 3> normal = cross_product_3d(face->vertex(1) - face->vertex(0), face->vertex(2) - face->vertex(0));
  const Point<3> centroid = face->center();
  Tensor<1, 3> radial;
  radial[1] = centroid[1] - ref.centre.y();
  radial[2] = centroid[2] - ref.centre.z();
  if (radial.norm() < 1e-12 || normal.norm() == 0.0) return std::nullopt;
  if (std::abs(normal * radial) < 0.9 * normal.norm() * radial.norm()) return std::nullopt;
  RadialFace out{1e300, 0.0, std::atan2(radial[2], radial[1])};
  for (unsigned v = 0; v < face->n_vertices(); ++v) {
    out.r_min = std::min(out.r_min, axis_distance(face->vertex(v), ref));
    out.r_max = std::max(out.r_max, axis_distance(face->vertex(v), ref));
  }
  return out;
}

bool holds_face(const RadialFace& f, const ReferenceNode& ref, double inner, double outer) {
  const bool on_rim = f.r_min >= outer * (1.0 - kCylinderTolerance);
  bool take = ref.tie == Tie::bore ? f.r_max <= inner * (1.0 + kCylinderTolerance) : on_rim;
  if (take && ref.tie == Tie::rim_patch) {
    const double patch_angle = std::atan2(ref.patch_point.z() - ref.centre.z(), ref.patch_point.y() - ref.centre.y());
    take = std::abs(std::remainder(f.angle - patch_angle, 2.0 * M_PI)) <= ref.patch_half_angle;
  }
  return take;
}

bool spans_a_plane(const Eigen::Matrix3d& scatter) {
  const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  return spread(1) > 1e-8 * spread(2);
}

std::array<std::pair<int, double>, 3> tie_line(unsigned component, const dealii::Point<3>& x, const ReferenceNode& ref) {
  const double rx = x[0] - ref.centre.x(), ry = x[1] - ref.centre.y(), rz = x[2] - ref.centre.z();
  switch (component) {
    case 0: return {{{0, 1.0}, {4, rz}, {5, -ry}}};   // u_x + θ_y r_z − θ_z r_y
    case 1: return {{{1, 1.0}, {3, -rz}, {5, rx}}};   // u_y + θ_z r_x − θ_x r_z
    default: return {{{2, 1.0}, {3, ry}, {4, -rx}}};  // u_z + θ_x r_y − θ_y r_x
  }
}

void throw_tie_error(const Problem& problem, const TieError& e) {
  const std::vector<const ReferenceNode*> nodes = tied_nodes(problem);
  const ReferenceNode& ref = *nodes.at(static_cast<std::size_t>(e.node));
  const std::string& source = problem.mesh.source;
  const auto group_name = [&](int g) { return problem.mesh.groups[static_cast<std::size_t>(g)].name; };
  const std::string body = "body '" + group_name(ref.group) + "'";
  const std::string set_by = ref.key.empty() ? "" : " (" + ref.key + ")";
  const std::string refine = ref.tie == Tie::rim_patch ? "raise fem.patch_pitches or fem.curvature_elements, or choose a smaller element size"
                             : ref.tie == Tie::hub_zone ? "raise fem.hub_radius or choose a smaller element size"
                                                        : "check the mesh";
  switch (e.kind) {
    case TieError::Kind::no_bore:
      throw io::InputError(source + ": " + body + " has no bore (its only cylindrical face is its rim): use "
                           "coupling_surface = \"split\", \"rim\" or \"body\"", "fem.coupling_surface");
    case TieError::Kind::no_node:
      throw io::InputError(source + ": " + body + ": its " + to_string(ref.tie) + set_by + " holds no FE node to tie '" + ref.name +
                               "' to: " + refine,
                           ref.key);
    case TieError::Kind::on_one_line:
      throw io::InputError(source + ": " + body + ": the FE nodes of its " + to_string(ref.tie) + set_by + " lie on one line, so the tie of '" +
                               ref.name + "' cannot hold the rotation about it: " + refine,
                           ref.key);
    case TieError::Kind::shared: {
      const ReferenceNode& other = *nodes.at(static_cast<std::size_t>(e.other));
      if (other.group == ref.group)
        throw io::InputError(source + ": body '" + group_name(ref.group) + "': its " + to_string(other.tie) + " and its " + to_string(ref.tie) +
                                 " share FE nodes" + (other.tie == Tie::hub_zone ? ": fem.hub_radius reaches the teeth; choose a smaller one" : ""),
                             other.tie == Tie::hub_zone ? "fem.hub_radius" : "");
      throw io::InputError(source + ": bodies '" + group_name(other.group) + "' and '" + group_name(ref.group) +
                           "' share nodes on their coupling surfaces");
    }
    case TieError::Kind::none: break;
  }
  throw std::logic_error("throw_tie_error: no error");
}

}  // namespace gearvib::fem
