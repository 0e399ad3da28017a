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

/// Straight-sided tetrahedra (corner nodes only) with one group per cell.
struct MeshData {
  std::vector<Eigen::Vector3d> nodes;       ///< m
  std::vector<std::array<int, 4>> cells;    ///< node indices, positively oriented
  std::vector<int> cell_group;              ///< index into `groups`, per cell
  std::vector<Group> groups;
  std::string source;                       ///< file name or "generated", for messages
  int n_second_order_cells = 0;             ///< tet10 cells read (their mid-edge nodes unused)

  int n_cells() const { return static_cast<int>(cells.size()); }
  int n_nodes() const { return static_cast<int>(nodes.size()); }
  /// Index of the group named `name`, or −1.
  int group_index(const std::string& name) const;
  /// Number of cells in group `g`.
  int n_cells_in(int g) const;
};

/// Signed volume of cell c (positive when the cell is positively oriented), m³.
double signed_volume(const MeshData& mesh, int c);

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
/// indices in range.
void check_mesh(const MeshData& mesh);

}  // namespace gearvib::fem
