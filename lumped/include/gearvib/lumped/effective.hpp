#pragma once
/// \file
/// The lumped model's effective stiffnesses: factors on the scene's stiffnesses that the lumped
/// model applies and the FE model ignores (scene table `[effective]`, written by `gearvib update`;
/// docs/update.md). The paper's bearing springs are "effective bearing stiffnesses": a soft hub in
/// series with a bearing, or a shaft stiffened by its hubs, is what such a factor absorbs.
///
/// Every stiffness a factor can scale enters K linearly: K = K_rest + Σ_j x_j K_j, where K_j is
/// that component's stiffness as written.
#include <string>
#include <vector>

#include "gearvib/lumped/scene.hpp"

namespace gearvib::lumped {

struct GearTrain;  // gear_train.hpp

/// One stiffness of the lumped model that a factor scales, addressed by its key path:
/// `mesh[i].stiffness`, `mesh[i].{pinion,gear}.bearing.{x,y,z,tilt[1],tilt[2]}`,
/// `countershaft[i].{axial,torsional,bending}_stiffness` (factors on EA, GJ and the bending
/// block EI with κGA, the geometry kept), `engine.torsional_stiffness`, `load.torsional_stiffness`.
struct StiffnessKey {
  enum class Kind { mesh, bearing, shaft_axial, shaft_torsion, shaft_bending, engine, load };
  Kind kind = Kind::mesh;
  int index = 0;      ///< 0-based: the mesh, the gear body (GearTrain::bodies) or the shaft
  int direction = 0;  ///< a bearing's: 0 x, 1 y, 2 z, 3 tilt about y, 4 tilt about z
  std::string path;   ///< as written (1-based indices)
};

/// Every stiffness key of `scene`, in the order the scene lists its components (meshes with their
/// bodies' bearings, counter-shafts, engine, load); a quasi-rigid shaft has no bending key.
std::vector<StiffnessKey> stiffness_keys(const Scene& scene);
/// The key at `path`; throws std::invalid_argument naming it, with the closest key of the scene
/// when one is close ("did you mean …").
StiffnessKey stiffness_key(const Scene& scene, const std::string& path);

/// The stiffness `key` names in `train` (N/m, N m/rad; for a shaft its EA, GJ or EI with the
/// factor applied).
double stiffness_of(const GearTrain& train, const StiffnessKey& key);
/// Multiplies that stiffness of `train` by `factor` (≥ 0).
void scale_stiffness(GearTrain& train, const StiffnessKey& key, double factor);

/// `[effective]` as TOML text: a comment, `origin`, then `[effective.factors]` with one
/// `"key" = factor` line per factor (17 significant digits).
std::string effective_table(const Effective& effective);

}  // namespace gearvib::lumped
