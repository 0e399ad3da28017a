#include "gearvib/fem/mesh_data.hpp"

#include <algorithm>
#include <cmath>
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

int n_connected_pieces(const MeshData& mesh) {
  std::vector<int> parent(mesh.nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> used(mesh.nodes.size(), 0);
  for (const auto& cell : mesh.cells)
    for (int k = 0; k < 4; ++k) {
      used[cell[k]] = 1;
      if (k > 0) parent[find(cell[k])] = find(cell[0]);
    }
  int pieces = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    if (used[n] && find(static_cast<int>(n)) == static_cast<int>(n)) ++pieces;
  return pieces;
}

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

}  // namespace gearvib::fem
