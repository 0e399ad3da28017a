#include "gearvib/fem/mesh_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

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
