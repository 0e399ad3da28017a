#pragma once
/// \file
/// Pictures of mode shapes: the outlines of the gear bodies and counter-shafts (rims, bores,
/// spokes, shaft generators) drawn undeformed in grey and displaced by one mode in colour, in
/// an end view (looking along −X: Y right, Z up) and a side view (X right, Y up). The same
/// outlines serve the lumped model (each body moving rigidly) and the FE model (the solid's
/// own displacement at the nodes nearest the outline), so the two pictures of a pair can be
/// read side by side: a disc that bends shows as a rim out of its plane in the side view.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::io {

/// A polyline on one body, with the displacement of each of its points in one mode.
struct Wire {
  std::vector<Eigen::Vector3d> points;        ///< undeformed, m
  std::vector<Eigen::Vector3d> displacement;  ///< same length as `points` (any common scale)
  int colour = 0;                             ///< palette index: the body's
};

/// One body's outline: curves of a cylinder along +X from `start` (the centre of its face at
/// the smaller x), `length` long, radii `outer` and `inner` (0: solid). A disc gets both face
/// rims, both bores and 8 spokes on the face at the larger x; a shaft (`shaft` true) its end circles and 8
/// generators.
std::vector<std::vector<Eigen::Vector3d>> cylinder_outline(const Eigen::Vector3d& start, double length,
                                                           double outer, double inner, bool shaft);

/// The outline of every body of `train` (GearTrain::bodies order, then the counter-shafts), as
/// cylinder_outline() gives them; `owner` gets each curve's body (shaft i: bodies.size() + i).
std::vector<std::vector<Eigen::Vector3d>> train_outline(const lumped::GearTrain& train, std::vector<int>& owner);
/// The name of each owner index of train_outline(): the bodies' names, then `countershaft1`, ….
std::vector<std::string> outline_part_names(const lumped::GearTrain& train);

/// The lumped model's displacement at point `p` of part `owner` (train_outline()'s numbering: a
/// body, or bodies.size() + i for counter-shaft i) in the full-coordinate shape `full`: a body
/// moves rigidly with its 6 coordinates; a counter-shaft's point blends linearly along X between
/// the rigid motions of its two end bodies (the lumped shaft has no other position).
Eigen::Vector3d lumped_displacement(const lumped::GearTrain& train, const lumped::System& system, const Eigen::VectorXd& full,
                                    int owner, const Eigen::Vector3d& p);

/// The lumped model's picture of one mode: every body's outline moving rigidly with its 6
/// coordinates in `full` (one full-coordinate shape of `system`, System::body_offset), each
/// counter-shaft's outline blended linearly along its length between the rigid motions of its
/// two end bodies (the lumped shaft has no other position).
std::vector<Wire> lumped_wires(const lumped::GearTrain& train, const lumped::System& system,
                               const Eigen::VectorXd& full);

/// One row of a shape picture: one model's wires, a label ("FE 1234.5 Hz") and a legend entry
/// per palette colour used (its body and, for example, its rigidity).
struct ShapeRow {
  std::string label;
  std::vector<Wire> wires;
  std::vector<std::pair<int, std::string>> legend;  ///< (colour, text)
};

/// The picture: one row per ShapeRow, each an end view and a side view on common axes (the
/// undeformed outline fixes them, so rows compare at a glance); each row's displacements are
/// scaled so that its largest is 8 % of the scene's size (the shapes' own scale is arbitrary).
/// `notes` go under the title, wrapped at words.
std::string shape_svg(const std::string& title, const std::vector<std::string>& notes,
                      const std::vector<ShapeRow>& rows);

}  // namespace gearvib::io
