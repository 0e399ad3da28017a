#pragma once
/// \file
/// What each model assumes for every component of the scene, side by side, and where the
/// lumped mode's strain energy sits: the two facts a verdict needs before it can say why.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::studies {

/// A component of the transmission as both models have it: decisions compare its kind and
/// index; `name` is for the writers.
struct Component {
  enum class Kind {
    countershaft,      ///< counter-shaft `index` (0-based)
    gear_body,         ///< body `index` of lumped::GearTrain::bodies
    gear_disc,         ///< body `index`'s disc between its fitted motion and its teeth
    bearings_of_body,  ///< the bearings of body `index`
    bearings,          ///< every bearing (what both models assume of them)
    mesh,              ///< mesh `index` (0-based)
    engine_and_load,   ///< the engine and load inertias and their springs
    /// what acts on body `index`'s hub node (bearings, engine or load spring, an elastic shaft's
    /// end), through its disc between the hub and its fitted motion
    hub_path,
  };
  Kind kind = Kind::mesh;
  int index = -1;    ///< as `kind` says; −1 for bearings and engine_and_load
  std::string name;  ///< `countershaft1`, `gear1`, `gear1 disc`, `bearings of gear1`, `gear1 hub path`, `bearings`, `mesh 1`, `engine and load`

  bool operator==(const Component& o) const { return kind == o.kind && index == o.index; }
  bool operator<(const Component& o) const { return kind != o.kind ? kind < o.kind : index < o.index; }
};
/// The components by kind, named as the writers print them (`body_name` for the body kinds).
Component countershaft_component(int i);
Component body_component(Component::Kind kind, int b, const std::string& body_name);
Component mesh_component(int i);
Component bearings_component();
Component engine_and_load_component();

/// The direction a stiffness or an energy share is taken in.
enum class Direction { axial, radial, tilt, torsion, bending, line_of_action, body_to_teeth, deformation };
/// `"axial"`, `"radial"`, `"tilt"`, `"torsion"`, `"bending"`, `"line of action"`, `"body to teeth"`, `"deformation"`.
const char* to_string(Direction d);
/// Whether a stiffness in direction `d` is a force per length (N/m), else a moment per angle.
bool is_translational(Direction d);

/// One component as each model takes it.
struct Assumption {
  Component component;
  std::string lumped, fe;
  bool differs = false;   ///< the two models assume different physics for it
  std::string difference; ///< when it differs, the difference in a few words ("quasi-rigid in the lumped model, elastic in the FE")
};

/// The assumptions of the lumped model of `scene` and of its FE model (generated or read mesh,
/// [fem] coupling_surface and shaft_ends): counter-shafts, gear bodies, bearings, meshes,
/// engine and load.
std::vector<Assumption> model_assumptions(const lumped::Scene& scene);

/// One component's stiffness in one direction in both models.
struct StiffnessComparison {
  Component component;
  Direction direction = Direction::axial;  ///< a shaft's axial, torsion, bending or tilt; a mesh's line of action; a disc's body to teeth
  std::optional<double> lumped;      ///< N/m or N m/rad; none where the lumped model is rigid
  double fe = 0.0;                   ///< the FE solid's, statically condensed onto its two bodies
  /// fe / lumped (0 where the lumped model is rigid: a finite FE stiffness against an infinite one)
  double ratio = 0.0;
};

/// Each counter-shaft's stiffness between its two bodies, from the FE model condensed onto the
/// reference nodes (`condensed`, on `coordinates`, fem::Solution::condensed_stiffness) and from
/// the lumped model (its Timoshenko elements with the inner nodes condensed out, or the
/// quasi-rigid link): dᵀKd of unit relative deformations of the two body centres: axial
/// stretch, twist, clamped-guided bending (relative translation, no end rotation; the mean of
/// the two planes) and tilt (relative rotation, no end translation; the mean of the two).
std::vector<StiffnessComparison> shaft_stiffness(const lumped::GearTrain& train, const Eigen::MatrixXd& condensed,
                                                 const std::vector<lumped::Coordinate>& coordinates);

/// A share of one lumped mode's strain energy.
struct EnergyShare {
  Component component;
  Direction direction = Direction::axial;  ///< axial, radial, tilt, torsion, bending, line of action
  double share = 0.0;     ///< of the mode's strain energy ω² (mass-normalised)
};

/// Where flexible lumped mode `mode` (0-based among all modes, rigid ones included) stores its
/// strain energy: each bearing direction, mesh, engine and load coupling, and each counter-shaft
/// direction (Timoshenko: axial, torsion, bending in both planes together; quasi-rigid: axial
/// and torsion). The shares sum to 1 (the components are all the springs of the model).
std::vector<EnergyShare> strain_energy_shares(const lumped::GearTrain& train, const lumped::System& system,
                                              const lumped::ModalResult& modes, int mode);

}  // namespace gearvib::studies
