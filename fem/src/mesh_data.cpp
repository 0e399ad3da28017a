#include "gearvib/fem/mesh_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <Eigen/Geometry>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::fem {

int MeshData::group_index(const std::string& name) const {
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (groups[g].name == name) return static_cast<int>(g);
  return -1;
}

int MeshData::n_cells_in(int g) const {
  return static_cast<int>(std::count(cell_group.begin(), cell_group.end(), g));
}

double signed_volume(const MeshData& mesh, int c) {
  const auto& v = mesh.cells[c];
  const Eigen::Vector3d a = mesh.nodes[v[1]] - mesh.nodes[v[0]];
  const Eigen::Vector3d b = mesh.nodes[v[2]] - mesh.nodes[v[0]];
  const Eigen::Vector3d d = mesh.nodes[v[3]] - mesh.nodes[v[0]];
  return a.dot(b.cross(d)) / 6.0;
}

namespace {

/// The 10 nodes of cell c: its corners, then its mid-edge nodes in kCellEdges order (the
/// edges' midpoints on a straight mesh).
std::array<Eigen::Vector3d, 10> cell_nodes(const MeshData& mesh, int c) {
  std::array<Eigen::Vector3d, 10> x;
  const auto& v = mesh.cells[static_cast<std::size_t>(c)];
  for (int k = 0; k < 4; ++k) x[k] = mesh.nodes[static_cast<std::size_t>(v[k])];
  for (int e = 0; e < 6; ++e)
    x[4 + e] = mesh.curved() ? mesh.mid_edge[static_cast<std::size_t>(c)][e] : 0.5 * (x[kCellEdges[e][0]] + x[kCellEdges[e][1]]);
  return x;
}

/// The Jacobian dx/dξ at ξ of the second-order map x(ξ) = Σ N_k(ξ) x_k, with the barycentric
/// L = (1 − ξ₁ − ξ₂ − ξ₃, ξ₁, ξ₂, ξ₃): N_a = L_a (2 L_a − 1) at corner a, 4 L_a L_b on edge (a, b).
Eigen::Matrix3d p2_jacobian(const std::array<Eigen::Vector3d, 10>& x, const Eigen::Vector3d& xi, Eigen::Vector3d* position = nullptr) {
  const double l[4] = {1.0 - xi.sum(), xi(0), xi(1), xi(2)};
  const Eigen::Vector3d dl[4] = {Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  Eigen::Matrix3d j = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int a = 0; a < 4; ++a) {
    j += x[a] * ((4.0 * l[a] - 1.0) * dl[a]).transpose();
    p += l[a] * (2.0 * l[a] - 1.0) * x[a];
  }
  for (int e = 0; e < 6; ++e) {
    const int a = kCellEdges[e][0], b = kCellEdges[e][1];
    j += x[4 + e] * (4.0 * (l[b] * dl[a] + l[a] * dl[b])).transpose();
    p += 4.0 * l[a] * l[b] * x[4 + e];
  }
  if (position) *position = p;
  return j;
}

/// The collapsed Gauss rule on the unit tetrahedron: ξ = (u, v(1 − u), w(1 − u)(1 − v)) with
/// dξ = (1 − u)² (1 − v) du dv dw and 5 Gauss–Legendre points in each of u, v, w on [0, 1];
/// exact to degree 7 (the Jacobian factor raises the degree in u by 2, in v by 1).
struct UnitRule {
  std::vector<Eigen::Vector3d> xi;
  std::vector<double> w;
};
const UnitRule& unit_rule() {
  static const UnitRule rule = [] {
    const double t[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    const double wt[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
    UnitRule r;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k) {
          const double u = 0.5 * (t[i] + 1.0), v = 0.5 * (t[j] + 1.0), w = 0.5 * (t[k] + 1.0);
          r.xi.emplace_back(u, v * (1.0 - u), w * (1.0 - u) * (1.0 - v));
          r.w.push_back(0.125 * wt[i] * wt[j] * wt[k] * (1.0 - u) * (1.0 - u) * (1.0 - v));
        }
    return r;
  }();
  return rule;
}

/// One key per edge, whichever way round its corner nodes come.
std::uint64_t edge_key(int a, int b) {
  return static_cast<std::uint64_t>(std::min(a, b)) << 32 | static_cast<std::uint32_t>(std::max(a, b));
}

/// The unit tetrahedron's corners and edge midpoints (the 10 nodes).
const std::array<Eigen::Vector3d, 10>& unit_nodes() {
  static const std::array<Eigen::Vector3d, 10> nodes = [] {
    std::array<Eigen::Vector3d, 10> n;
    n[0] = Eigen::Vector3d::Zero(), n[1] = Eigen::Vector3d::UnitX(), n[2] = Eigen::Vector3d::UnitY(), n[3] = Eigen::Vector3d::UnitZ();
    for (int e = 0; e < 6; ++e) n[4 + e] = 0.5 * (n[kCellEdges[e][0]] + n[kCellEdges[e][1]]);
    return n;
  }();
  return nodes;
}

}  // namespace

void cell_quadrature(const MeshData& mesh, int c, std::vector<CellQuadraturePoint>& out) {
  const auto x = cell_nodes(mesh, c);
  const UnitRule& rule = unit_rule();
  out.resize(rule.xi.size());
  for (std::size_t q = 0; q < rule.xi.size(); ++q) {
    const Eigen::Matrix3d j = p2_jacobian(x, rule.xi[q], &out[q].x);
    out[q].weight = j.determinant() * rule.w[q];
  }
}

bool cell_is_straight(const MeshData& mesh, int c) {
  if (!mesh.curved()) return true;
  const auto& v = mesh.cells[static_cast<std::size_t>(c)];
  for (int e = 0; e < 6; ++e) {
    const Eigen::Vector3d& a = mesh.nodes[static_cast<std::size_t>(v[kCellEdges[e][0]])];
    const Eigen::Vector3d& b = mesh.nodes[static_cast<std::size_t>(v[kCellEdges[e][1]])];
    if ((mesh.mid_edge[static_cast<std::size_t>(c)][e] - 0.5 * (a + b)).norm() > 1e-12 * (a - b).norm()) return false;
  }
  return true;
}

double min_jacobian(const MeshData& mesh, int c) {
  if (cell_is_straight(mesh, c)) return 6.0 * signed_volume(mesh, c);
  const auto x = cell_nodes(mesh, c);
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& xi : unit_nodes()) lowest = std::min(lowest, p2_jacobian(x, xi).determinant());
  for (const auto& xi : unit_rule().xi) lowest = std::min(lowest, p2_jacobian(x, xi).determinant());
  return lowest;
}

std::vector<int> piece_of_cell(const MeshData& mesh) {
  std::vector<int> parent(mesh.nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& cell : mesh.cells)
    for (int k = 1; k < 4; ++k) parent[find(cell[k])] = find(cell[0]);
  std::vector<int> label(mesh.nodes.size(), -1), piece(mesh.cells.size());
  int n = 0;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    int& l = label[find(mesh.cells[c][0])];
    if (l < 0) l = n++;
    piece[c] = l;
  }
  return piece;
}

int n_connected_pieces(const MeshData& mesh, int g) {  // g < 0: every cell
  std::vector<int> parent(mesh.nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> used(mesh.nodes.size(), 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (g >= 0 && mesh.cell_group[c] != g) continue;
    const auto& cell = mesh.cells[c];
    for (int k = 0; k < 4; ++k) {
      used[cell[k]] = 1;
      if (k > 0) parent[find(cell[k])] = find(cell[0]);
    }
  }
  int pieces = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    if (used[n] && find(static_cast<int>(n)) == static_cast<int>(n)) ++pieces;
  return pieces;
}

int n_connected_pieces(const MeshData& mesh) { return n_connected_pieces(mesh, -1); }

void check_mesh(const MeshData& mesh) {
  const auto fail = [&](const std::string& sentence) {
    throw io::InputError(mesh.source + ": " + sentence);
  };
  if (mesh.cells.empty()) fail("the mesh has no tetrahedra in any physical volume");
  if (mesh.cell_group.size() != mesh.cells.size()) fail("every cell needs a physical volume");
  const int n = mesh.n_nodes();
  for (const auto& cell : mesh.cells)
    for (int v : cell)
      if (v < 0 || v >= n) fail("a cell refers to node " + std::to_string(v) + " that does not exist");
  // A cell is degenerate when its volume is tiny against the cube of its longest edge.
  int inverted = 0, degenerate = 0, first_bad = -1;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const auto& v = mesh.cells[c];
    double edge = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) edge = std::max(edge, (mesh.nodes[v[a]] - mesh.nodes[v[b]]).norm());
    const double vol = signed_volume(mesh, c);
    if (!(std::abs(vol) > 1e-10 * edge * edge * edge)) {
      ++degenerate;
      if (first_bad < 0) first_bad = c;
    } else if (vol < 0.0) {
      ++inverted;
      if (first_bad < 0) first_bad = c;
    }
  }
  if (inverted + degenerate > 0)
    fail(std::to_string(inverted) + " inverted and " + std::to_string(degenerate) +
         " degenerate tetrahedra (negative or zero volume), the first is cell " +
         std::to_string(first_bad + 1) + " of physical volume '" +
         mesh.groups[mesh.cell_group[first_bad]].name + "'");
  if (mesh.curved()) check_curved_cells(mesh);
}

void check_curved_cells(const MeshData& mesh) {
  const auto fail = [&](const std::string& sentence) { throw io::InputError(mesh.source + ": " + sentence); };
  const auto name = [&](int c) {
    return "cell " + std::to_string(c + 1) + " of physical volume '" + mesh.groups[static_cast<std::size_t>(mesh.cell_group[static_cast<std::size_t>(c)])].name + "'";
  };
  if (mesh.mid_edge.size() != mesh.cells.size()) fail("the mid-edge nodes do not match the cells");
  // One mid-edge node per edge: cells that share an edge must curve it alike.
  std::unordered_map<std::uint64_t, std::pair<int, Eigen::Vector3d>> edges;
  edges.reserve(7 * mesh.nodes.size());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const auto& v = mesh.cells[static_cast<std::size_t>(c)];
    for (int e = 0; e < 6; ++e) {
      const Eigen::Vector3d& x = mesh.mid_edge[static_cast<std::size_t>(c)][e];
      if (!x.allFinite()) fail("a mid-edge node of " + name(c) + " is not a finite point");
      const int a = v[kCellEdges[e][0]], b = v[kCellEdges[e][1]];
      const auto [it, inserted] = edges.try_emplace(edge_key(a, b), c, x);
      const double length = (mesh.nodes[static_cast<std::size_t>(a)] - mesh.nodes[static_cast<std::size_t>(b)]).norm();
      if (!inserted && (it->second.second - x).norm() > 1e-9 * length)
        fail(name(it->second.first) + " and " + name(c) + " share the edge from node " + std::to_string(a + 1) + " to node " +
             std::to_string(b + 1) + " but give it different mid-edge nodes (a straight 4-node tetrahedron beside a curved "
             "10-node one, or a mesh that is not conforming)");
    }
  }
  // det J > 0 everywhere the solver integrates: a mid-edge node pushed too far folds the cell.
  int inverted = 0, first = -1;
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (!cell_unfolded(mesh, c)) {
      if (first < 0) first = c;
      ++inverted;
    }
  const double first_det = first < 0 ? 0.0 : min_jacobian(mesh, first) / (6.0 * std::abs(signed_volume(mesh, first)));
  if (inverted > 0)
    fail(std::to_string(inverted) + " curved tetrahedra are inverted by their mid-edge nodes (det J <= 0 at a node or "
         "quadrature point), the first is " + name(first) + " (its smallest det J is " + io::format("%.3g", first_det) +
         " times its straight-sided value): move its mid-edge nodes back toward the edges' midpoints, or let Gmsh "
         "optimise the high-order mesh (Mesh.HighOrderOptimize)");
}

bool cell_unfolded(const MeshData& mesh, int c) {
  return min_jacobian(mesh, c) > 1e-6 * 6.0 * std::abs(signed_volume(mesh, c));
}

std::vector<std::pair<int, int>> straighten_folded_cells(MeshData& mesh) {
  std::vector<std::pair<int, int>> straightened;
  if (!mesh.curved()) return straightened;
  std::vector<int> folded;
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (!cell_unfolded(mesh, c)) folded.push_back(c);
  if (folded.empty()) return straightened;
  // every (cell, local edge) on each edge, by its corner pair
  std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>> on_edge;
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int e = 0; e < 6; ++e)
      on_edge[edge_key(mesh.cells[c][kCellEdges[e][0]], mesh.cells[c][kCellEdges[e][1]])].emplace_back(c, e);
  for (int c : folded) {
    while (!cell_unfolded(mesh, c)) {
      const auto& v = mesh.cells[static_cast<std::size_t>(c)];
      int worst = -1;
      double deviation = 0.0;
      for (int e = 0; e < 6; ++e) {
        const Eigen::Vector3d& a = mesh.nodes[static_cast<std::size_t>(v[kCellEdges[e][0]])];
        const Eigen::Vector3d& b = mesh.nodes[static_cast<std::size_t>(v[kCellEdges[e][1]])];
        const double d = (mesh.mid_edge[static_cast<std::size_t>(c)][e] - 0.5 * (a + b)).norm() / (a - b).norm();
        if (d > deviation) deviation = d, worst = e;
      }
      if (worst < 0) break;  // straight and still folded: check_mesh() names it
      const int a = v[kCellEdges[worst][0]], b = v[kCellEdges[worst][1]];
      const Eigen::Vector3d mid = 0.5 * (mesh.nodes[static_cast<std::size_t>(a)] + mesh.nodes[static_cast<std::size_t>(b)]);
      for (const auto& [cell, e] : on_edge[edge_key(a, b)]) mesh.mid_edge[static_cast<std::size_t>(cell)][e] = mid;
      straightened.emplace_back(c, worst);
    }
  }
  return straightened;
}

int shared_nodes(const MeshData& mesh, int a, int b) {
  std::vector<char> in(mesh.nodes.size(), 0);  // bit 1: a node of group a, bit 2: of group b
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int g = mesh.cell_group[static_cast<std::size_t>(c)];
    const char bit = g == a ? 1 : g == b ? 2 : 0;
    if (bit)
      for (int n : mesh.cells[static_cast<std::size_t>(c)]) in[static_cast<std::size_t>(n)] |= bit;
  }
  return static_cast<int>(std::count(in.begin(), in.end(), 3));
}

double representative_size(const MeshData& mesh) {
  double volume = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) volume += std::abs(signed_volume(mesh, c));
  return std::cbrt(volume / std::max(1, mesh.n_cells()));
}

MeshStatistics mesh_statistics(const MeshData& mesh) {
  MeshStatistics st;
  const double inf = std::numeric_limits<double>::infinity();
  const auto reset = [&](MeshPartStatistics& p, const std::string& name) {
    p.name = name;
    p.min_edge = inf;
    p.max_edge = 0.0;
  };
  st.groups.resize(mesh.groups.size());
  for (std::size_t g = 0; g < mesh.groups.size(); ++g) reset(st.groups[g], mesh.groups[g].name);
  reset(st.all, "all");
  static constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const auto& v = mesh.cells[static_cast<std::size_t>(c)];
    double sum = 0.0, lo = inf, hi = 0.0;
    for (const auto& e : kEdges) {
      const double l = (mesh.nodes[static_cast<std::size_t>(v[e[1]])] - mesh.nodes[static_cast<std::size_t>(v[e[0]])]).norm();
      sum += l * l;
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    const double quality = sum > 0.0 ? 12.0 * std::pow(3.0 * std::abs(signed_volume(mesh, c)), 2.0 / 3.0) / sum : 0.0;
    const int g = mesh.cell_group[static_cast<std::size_t>(c)];
    for (MeshPartStatistics* p : {&st.all, g >= 0 && g < static_cast<int>(st.groups.size()) ? &st.groups[static_cast<std::size_t>(g)] : nullptr}) {
      if (!p) continue;
      ++p->cells;
      p->min_edge = std::min(p->min_edge, lo);
      p->max_edge = std::max(p->max_edge, hi);
      if (quality < p->worst_quality || p->worst_cell < 0) p->worst_quality = quality, p->worst_cell = c;
    }
  }
  // a part without cells reports 0, not infinity
  if (st.all.cells == 0) st.all.min_edge = 0.0;
  for (auto& p : st.groups)
    if (p.cells == 0) p.min_edge = 0.0;
  return st;
}

std::string mesh_statistics_table(const MeshStatistics& st) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "  %-16s %9s %12s %12s %13s %10s\n", "body", "cells", "edge min mm", "edge max mm",
                "worst quality", "(cell)");
  out += line;
  std::vector<const MeshPartStatistics*> parts;
  for (const auto& p : st.groups) parts.push_back(&p);
  parts.push_back(&st.all);
  for (const MeshPartStatistics* p : parts) {
    std::snprintf(line, sizeof line, "  %-16s %9d %12.3f %12.3f %13.3f %10d\n", p->name.c_str(), p->cells, 1e3 * p->min_edge,
                  1e3 * p->max_edge, p->worst_quality, p->worst_cell + 1);
    out += line;
  }
  return out;
}

std::string size_saturation_warning(double requested, const MeshStatistics& st) {
  if (!(st.all.max_edge > 0.0) || requested <= 1.5 * st.all.max_edge) return "";
  return "element size " + io::format("%.4g m", requested) + " saturates: the longest edge of the mesh is " +
         io::format("%.4g m", st.all.max_edge) +
         " (the curvature sizing, [fem] curvature_elements per circle, and the bodies' own dimensions bound the cells), "
         "so a size above that changes little";
}

}  // namespace gearvib::fem
