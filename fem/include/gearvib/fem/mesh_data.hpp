#pragma once
/// \file
/// A tetrahedral volume mesh with named body groups: what the FE model is built from, whether
/// Gmsh generated it from a scene or a user gave it as a mesh file. No deal.II, no Gmsh here.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gearvib::fem {

/// A named set of cells (a Gmsh physical volume: `pinion_1`, `gear_1`, `countershaft_1`, …).
struct Group {
  int tag = 0;       ///< the physical tag in the file
  std::string name;  ///< the physical name
};

/// The six edges of a tetrahedron in deal.II's order (FE_SimplexP(2)'s support points 4–9):
/// (0,1), (1,2), (2,0), (0,3), (1,3), (2,3), as corner positions within the cell.
inline constexpr int kCellEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
/// Gmsh's Tet10 node (4–9) on each of those edges: Gmsh orders its edges (0,1), (1,2), (2,0),
/// (3,0), (3,2), (3,1), so node 8 lies on edge 2–3 and node 9 on edge 1–3.
inline constexpr int kGmshMidEdgeNode[6] = {4, 5, 6, 7, 9, 8};

/// Tetrahedra with one group per cell: straight-sided (corner nodes only), or curved
/// (second-order, isoparametric) when `mid_edge` holds the 6 mid-edge nodes of every cell.
struct MeshData {
  std::vector<Eigen::Vector3d> nodes;       ///< m
  std::vector<std::array<int, 4>> cells;    ///< node indices, positively oriented
  std::vector<int> cell_group;              ///< index into `groups`, per cell
  std::vector<Group> groups;
  std::string source;                       ///< file name or "generated", for messages
  int n_second_order_cells = 0;             ///< tet10 cells read or generated
  /// Per cell, the mid-edge node of each edge in kCellEdges order, m (a tet4 cell of a mixed
  /// file: the edges' midpoints). Empty: straight cells.
  std::vector<std::array<Eigen::Vector3d, 6>> mid_edge;

  bool curved() const { return !mid_edge.empty(); }
  /// The same cells, straight-sided (the mid-edge nodes dropped).
  void make_straight() { mid_edge.clear(); }
  int n_cells() const { return static_cast<int>(cells.size()); }
  int n_nodes() const { return static_cast<int>(nodes.size()); }
  /// Index of the group named `name`, or −1.
  int group_index(const std::string& name) const;
  /// Number of cells in group `g`.
  int n_cells_in(int g) const;
};

/// Signed volume of cell c's straight-sided tetrahedron (positive when positively oriented), m³.
double signed_volume(const MeshData& mesh, int c);

/// A point of a cell's quadrature: where it lies and its weight det J · w (m³).
struct CellQuadraturePoint {
  Eigen::Vector3d x;
  double weight = 0.0;
};
/// The quadrature points of cell c on its own geometry (curved when the mesh is): a collapsed
/// (Duffy) 5 × 5 × 5 Gauss rule, exact for polynomials of degree 7 on a second-order cell
/// (mass, first and second moments). Appends to `out` after clearing it.
void cell_quadrature(const MeshData& mesh, int c, std::vector<CellQuadraturePoint>& out);
/// Whether cell c is straight-sided: every mid-edge node within 1e-12 of its edge's length of the
/// edge's midpoint (an affine cell; most interior cells of a generated curved mesh).
bool cell_is_straight(const MeshData& mesh, int c);
/// The smallest det J of cell c's map from the unit tetrahedron over its 10 nodes and the
/// points of cell_quadrature() (6 × its straight volume when the cell is straight), m³.
double min_jacobian(const MeshData& mesh, int c);

/// The connected piece (0, 1, …) of every cell: cells that share a node are in one piece.
std::vector<int> piece_of_cell(const MeshData& mesh);

/// The number of connected pieces of the mesh (cells that share a node are connected).
int n_connected_pieces(const MeshData& mesh);
/// The same for the cells of group `g` alone (g < 0: all cells).
int n_connected_pieces(const MeshData& mesh, int g);
/// The number of nodes that cells of group `a` and cells of group `b` share.
int shared_nodes(const MeshData& mesh, int a, int b);
/// The mesh's representative element size (V / cells)^(1/3), V the cells' total volume, m.
double representative_size(const MeshData& mesh);

/// What Gmsh users read of a mesh, per group and for all of it: cells, the shortest and longest
/// edge, and the worst cell by the mean-ratio quality η = 12 (3|V|)^(2/3) / Σ l_e² over its six
/// edges (1 for a regular tetrahedron, → 0 as a cell flattens; Liu & Joe 1994).
struct MeshPartStatistics {
  std::string name;  ///< the group's, or "all"
  int cells = 0;
  double min_edge = 0.0, max_edge = 0.0;  ///< m
  double worst_quality = 1.0;
  int worst_cell = -1;  ///< 0-based, into MeshData::cells
};
struct MeshStatistics {
  std::vector<MeshPartStatistics> groups;  ///< as MeshData::groups
  MeshPartStatistics all;
};
MeshStatistics mesh_statistics(const MeshData& mesh);
/// The statistics as an aligned table, one line per group and one for all.
std::string mesh_statistics_table(const MeshStatistics& statistics);
/// When a requested element size is above 1.5 × the longest edge the mesh has, one sentence
/// saying that it saturates and at what (the curvature sizing and the bodies' own dimensions
/// bound the cells there); "" otherwise.
std::string size_saturation_warning(double requested, const MeshStatistics& statistics);

/// Checks what every FE run relies on and throws io::InputError naming `mesh.source` when it
/// fails: at least one cell, every cell in a group, no inverted or degenerate cell, node
/// indices in range; on a curved mesh also finite mid-edge nodes, one mid-edge node per edge
/// shared by several cells, and det J > 0 at every node and quadrature point of every cell.
void check_mesh(const MeshData& mesh);
/// The curved-cell part of check_mesh() alone.
void check_curved_cells(const MeshData& mesh);
/// Whether cell c's det J stays positive (above 1e-6 of its straight-sided value) at every node
/// and quadrature point: what check_curved_cells() asks of each cell.
bool cell_unfolded(const MeshData& mesh, int c);
/// Unfolds the curved cells that fold: in each, the edge whose mid-edge node lies farthest from
/// its chord's midpoint (relative to its length) is made straight, in every cell sharing it,
/// until the cell is valid. Returns each edge made straight once, as (cell, edge in kCellEdges
/// order) of the folded cell. For generated meshes (a user's mesh is refused instead: nothing
/// the user wrote is changed).
std::vector<std::pair<int, int>> straighten_folded_cells(MeshData& mesh);

}  // namespace gearvib::fem
