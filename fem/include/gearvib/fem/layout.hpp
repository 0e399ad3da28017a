#pragma once
/// \file
/// The FE geometry of a scene as plain data: one annular disc per gear body and one cylinder
/// per counter-shaft, at the positions of docs/model.md, with the physical-group names
/// that mesh files must use. No Gmsh here (generate_mesh.hpp meshes it).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/scene.hpp"

namespace gearvib::fem {

/// A solid or hollow cylinder along +X.
struct Cylinder {
  std::string group;       ///< physical-group name: `pinion_1`, `gear_1`, `countershaft_1`, …
  Eigen::Vector3d start;   ///< centre of the face at the smaller x, m
  double length = 0.0;     ///< m, along +X
  double outer_radius = 0.0, inner_radius = 0.0;  ///< m
  /// m: the hub zone of a solid disc with `split` coupling (0 none): every node of the body
  /// within this radius of its axis is tied to the body's hub node. generate_mesh() puts a
  /// regular octagonal prism inscribed in it into the mesh, so that the zone has nodes on its
  /// edge at any element size.
  double hub_radius = 0.0;
  lumped::Material material;
};

/// Every body of the FE model of a scene.
struct Layout {
  std::vector<Cylinder> bodies;   ///< gear bodies, in the order of lumped::GearTrain::bodies
  std::vector<Eigen::Vector3d> centres;  ///< body centres (the lumped model's), m
  std::vector<Cylinder> shafts;   ///< counter-shafts 1..n−1, centre of gear i to centre of pinion i+1
  /// The default element size: half the thinnest of face widths, shaft diameters and disc walls.
  double default_element_size() const;
  /// Total solid volume of the bodies and shafts (a shaft's part inside a bore counted once), m³.
  double volume() const;
};

/// The physical-group name of body b (0-based, as lumped::GearTrain::bodies): `pinion_1`, `gear_1`, …
std::string body_group_name(int b);
/// `countershaft_1`, … for shaft i (0-based).
std::string shaft_group_name(int i);
/// A group's name as the lumped model spells the same body in sentences: `pinion_2` → `pinion2`,
/// `countershaft_1` → `countershaft1`; any other name (a mesh file's own) as it is.
std::string group_label(const std::string& group);

/// The FE geometry of a valid transmission scene. Each disc is centred on its body's centre,
/// `face_width` thick, from its bore (the lumped model's inner radius) to its outer radius;
/// each counter-shaft runs from the mid-plane of gear i to the mid-plane of pinion i+1, so it
/// fills the inner half of each bore and leaves the outer half open: the FE model then holds
/// exactly the lumped model's disc and shaft masses. With `[fem] shaft_ends = "through"` each
/// shaft runs through both discs' whole face width instead (a full-width joint; the shaft is
/// (b_g + b_p)/2 longer and heavier than the lumped one). Throws io::InputError (naming `source`
/// and the key) where the scene cannot be built as solids: a bore that does not fit its shaft,
/// discs of one counter-shaft that overlap, or an explicit mass or inertia, which a solid
/// cannot honour; and a hub zone (`[fem] hub_radius`, default a quarter of the outer radius, for
/// solid discs with `split` coupling) that is not smaller than its disc.
Layout make_layout(const lumped::Scene& scene, const std::string& source);

}  // namespace gearvib::fem
