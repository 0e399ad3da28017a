#pragma once
/// \file
/// Meshing a Layout with the Gmsh C++ API (OpenCASCADE kernel): every disc and shaft a volume,
/// each counter-shaft fused conformally with its two discs, one named physical volume per body.
#include <functional>
#include <string>

#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/mesh_data.hpp"

namespace gearvib::fem {

/// How to mesh.
struct MeshOptions {
  double element_size = 0.0;    ///< m, the largest element edge (> 0)
  int curvature_elements = 24;  ///< elements per full circle on curved faces
  /// Order of the cells: 1 (tet4) or 2 (tet10, whose mid-edge nodes Gmsh places on the CAD
  /// surfaces: curved cells; Gmsh optimises the high-order mesh where one would fold).
  int order = 1;
  /// With order 2: mid-edge nodes at the edges' midpoints instead (Mesh.SecondOrderLinear, the
  /// straight-sided geometry of a P2 model on a tet4 mesh; what the CalculiX benchmark uses).
  bool straight_edges = false;
  /// The element size at the circles where a counter-shaft meets its discs, as a fraction of
  /// element_size, in (0, 1] (1: no grading). The shaft-disc joint is a re-entrant corner of the
  /// solid; its stress singularity makes the bending and tilt frequencies converge about as
  /// that size, not as h^2 to h^4. Below 1 the cells grow linearly from this size at the
  /// circles to element_size (half a size per unit of distance), and sizes no longer extend
  /// from the boundary curves into faces and volumes (Mesh.MeshSizeExtendFromBoundary = 0),
  /// so that the small size stays at the corners.
  double corner_refinement = 1.0;
  bool verbose = false;         ///< let Gmsh print its log
};

/// Meshes the layout in memory: tet4, or with order 2 curved tet10 (MeshData::mid_edge).
MeshData generate_mesh(const Layout& layout, const MeshOptions& options);

/// Meshes the layout and writes it to `path`: ASCII MSH 4.1 for `.msh`, Abaqus input (for
/// CalculiX) for `.inp`, chosen by the extension. Writes a temporary file beside `path` and
/// renames it, so that a failed run leaves any earlier file intact. Returns the mesh written.
MeshData write_mesh(const Layout& layout, const MeshOptions& options, const std::string& path);

}  // namespace gearvib::fem
