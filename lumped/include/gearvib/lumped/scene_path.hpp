#pragma once
/// \file
/// Numeric scene keys addressed by their path (`mesh[3].position_angle`), for sweeps.

#include <functional>
#include <string>

#include "gearvib/lumped/scene.hpp"

namespace gearvib::lumped {

/// What a change of a key touches, from least to most work to redo.
enum class ChangeKind {
  forcing,  ///< transmission error or damping: the modes stay
  meshes,   ///< a mesh's angles or stiffness: only the mesh springs change
  model,    ///< anything else: the model is rebuilt
};

/// A setter for the numeric key at `path` (1-based indices as in the scene's messages):
/// material.*, engine.* / load.*, mesh[i].{position_angle, pressure_angle, helix_angle,
/// stiffness}, mesh[i].{pinion,gear}.{teeth, pitch_radius, face_width, outer_radius,
/// bore_radius, mass, inertia[k], bearing.{x,y,z,tilt[k]}, material.*},
/// mesh[i].transmission_error[k].{amplitude, phase} (without [k]: every harmonic of mesh i),
/// countershaft[i].{length, diameter, bore_diameter, elements, material.*},
/// damping.modal_ratio, operating.input_speed_rpm, and `rotation` = γ_1 (±1, later meshes
/// alternate).
/// Throws std::invalid_argument naming the path when it is not such a key of `scene`.
struct SceneKey {
  std::string path;
  ChangeKind kind = ChangeKind::model;
  std::function<void(Scene&, double)> set;
  std::string unit;  ///< of the value: "deg", "N/m", "m", … ("" none: counts, ratios, Poisson's ratio)
};
SceneKey scene_key(const Scene& scene, const std::string& path);
/// "mesh[3].position_angle (deg)": the key's path and unit, for an axis.
std::string axis_label(const SceneKey& key);

}  // namespace gearvib::lumped
