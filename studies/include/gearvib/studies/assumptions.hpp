#pragma once
/// \file
/// What each model assumes for every component of the scene, side by side, and where the
/// lumped mode's strain energy sits: the two facts a verdict needs before it can say why.
#include <string>
#include <vector>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::studies {

/// One component as each model takes it.
struct Assumption {
  std::string component;  ///< `countershaft1`, `gear1`, `bearings of gear1`, `mesh 1`, `engine`, …
  std::string lumped, fe;
  bool differs = false;   ///< the two models assume different physics for it
  std::string difference; ///< when it differs, the difference in a few words ("quasi-rigid in the lumped model, elastic in the FE")
};

/// The assumptions of the lumped model of `scene` and of its FE model (generated or read mesh,
/// [fem] coupling_surface and shaft_ends): counter-shafts, gear bodies, bearings, meshes,
/// engine and load.
std::vector<Assumption> model_assumptions(const lumped::Scene& scene);

/// A share of one lumped mode's strain energy.
struct EnergyShare {
  std::string component;  ///< as Assumption::component
  std::string direction;  ///< `axial`, `radial`, `tilt`, `torsion`, `bending`, `line of action`
  double share = 0.0;     ///< of the mode's strain energy ω² (mass-normalised)
};

/// Where flexible lumped mode `mode` (0-based among all modes, rigid ones included) stores its
/// strain energy: each bearing direction, mesh, engine and load coupling, and each counter-shaft
/// direction (Timoshenko: axial, torsion, bending in both planes together; quasi-rigid: axial
/// and torsion). The shares sum to 1 (the components are all the springs of the model).
std::vector<EnergyShare> strain_energy_shares(const lumped::GearTrain& train, const lumped::System& system,
                                              const lumped::ModalResult& modes, int mode);

}  // namespace gearvib::studies
