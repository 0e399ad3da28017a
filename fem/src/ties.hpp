#pragma once
// The RBE2 ties of the reference nodes (private header): which FE coordinates a tie holds, its
// constraint lines, and its input errors as facts. One process decides them on the whole mesh
// (dof_map.hpp), the ranks of an MPI run each on its part (rank_dofs.hpp); docs/fem.md describes
// the coupling surfaces.
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <deal.II/base/point.h>
#include <deal.II/dofs/dof_handler.h>

#include "gearvib/fem/problem.hpp"

namespace gearvib::fem {

/// The reference nodes in the order of their ties: Problem::references, then the teeth nodes.
std::vector<const ReferenceNode*> tied_nodes(const Problem& problem);

/// Distance of `p` from the node's axis (a line along X through its centre).
inline double axis_distance(const dealii::Point<3>& p, const ReferenceNode& ref) {
  return std::hypot(p[1] - ref.centre.y(), p[2] - ref.centre.z());
}

/// Relative; the nodes of a cylinder lie on it.
inline constexpr double kCylinderTolerance = 1e-3;

/// A face of the node's body on its boundary or on an interface with another body, whose normal
/// is radial about the node's axis: its radii and the angle of its centroid about the axis.
struct RadialFace {
  double r_min = 0.0, r_max = 0.0, angle = 0.0;
};
/// Face `f` of `cell` (of the node's group) as a RadialFace, or none when it is inside the body
/// or not radial. On the ranks, only faces of their own cells (a ghost cell's outer faces look
/// like boundary).
std::optional<RadialFace> radial_face(const dealii::DoFHandler<3>::active_cell_iterator& cell, unsigned f, const ReferenceNode& ref);
/// Whether a bore tie finds no bore: the body's radial faces span no radii below its rim.
inline bool no_bore(const ReferenceNode& ref, double inner, double outer) {
  return ref.tie == Tie::bore && !(inner < outer * (1.0 - kCylinderTolerance));
}
/// Whether a rim, bore or rim-patch tie holds face `f`, given the smallest and largest radius of
/// the body's radial faces.
bool holds_face(const RadialFace& f, const ReferenceNode& ref, double inner, double outer);
/// Whether a body or hub-zone tie holds a coordinate of its body at `p`.
inline bool holds_point(const dealii::Point<3>& p, const ReferenceNode& ref) {
  return ref.tie == Tie::body || axis_distance(p, ref) <= ref.hub_radius * (1.0 + 1e-3);
}
/// Whether the tied points (their scatter about any point) span a plane: else the node's
/// rotation about their line is free.
bool spans_a_plane(const Eigen::Matrix3d& scatter);

/// The RBE2 line of a tied coordinate of displacement component `component` at `x`: u_i = u_R +
/// θ_R × (x − c), as (coordinate of the node, 0…5, weight), by ascending coordinate.
std::array<std::pair<int, double>, 3> tie_line(unsigned component, const dealii::Point<3>& x, const ReferenceNode& ref);

/// An input error of the ties, as facts: the node (index into tied_nodes()) and, for two ties
/// that share coordinates, the other one.
struct TieError {
  enum class Kind { none, no_bore, no_node, on_one_line, shared } kind = Kind::none;
  int node = -1, other = -1;
};
/// Throws the io::InputError that words `e` (naming the mesh, the bodies and the key to change).
[[noreturn]] void throw_tie_error(const Problem& problem, const TieError& e);

}  // namespace gearvib::fem
