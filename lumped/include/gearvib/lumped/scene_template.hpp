#pragma once
/// \file
/// A scene to start from: every key with its unit, default and rule as a comment (docs/scene.md).

#include <string>

namespace gearvib::lumped {

/// The text of an annotated scene of `meshes` meshes (1…200) that every command runs: steel
/// spur pairs of module 3 mm (30 and 45 teeth), n − 1 Timoshenko counter-shafts, one
/// transmission-error harmonic per mesh, 2 % modal damping and an input speed. Throws
/// io::InputError "meshes = N: must lie in 1..200" otherwise.
std::string scene_template(int meshes);

}  // namespace gearvib::lumped
