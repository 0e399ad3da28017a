#pragma once
/// \file
/// The scene: one transmission as the user wrote it (docs/scene.md), a plain validated value.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gearvib::lumped {

/// Isotropic linear-elastic material.
struct Material {
  double youngs_modulus = 0.0;  ///< E, Pa, > 0
  double poisson_ratio = 0.0;   ///< ν, in (−1, 0.5)
  double density = 0.0;         ///< ρ, kg/m³, > 0
};

/// Bearing springs acting on a gear body's own centre coordinates; absent entries are zero.
struct Bearing {
  double x = 0.0, y = 0.0, z = 0.0;  ///< translational stiffness, N/m, ≥ 0
  std::array<double, 2> tilt{{0.0, 0.0}};  ///< tilt stiffness about Y and Z, N m/rad, ≥ 0
};

/// One gear body (pinion or gear) of a mesh.
struct GearBody {
  int teeth = 0;                 ///< number of teeth, ≥ 1
  double pitch_radius = 0.0;     ///< m, > 0
  double face_width = 0.0;       ///< m, > 0
  std::optional<double> outer_radius;  ///< m, disc outer radius (default: pitch radius)
  std::optional<double> bore_radius;   ///< m, disc inner radius (default: shaft radius or 0)
  std::optional<double> mass;          ///< kg, overrides the disc's mass
  std::optional<std::array<double, 3>> inertia;  ///< [I_x, I_y, I_z], kg m², overrides the disc's
  std::optional<Material> material;    ///< overrides the scene material for this body
  Bearing bearing;
};

/// One harmonic of a mesh's static transmission error.
struct TransmissionErrorHarmonic {
  int harmonic = 1;        ///< k ≥ 1: excites at k × the mesh frequency
  double amplitude = 0.0;  ///< m, peak value, ≥ 0
  double phase = 0.0;      ///< Φ_i,k, degrees
};

/// Mean rotation of a mesh's pinion: cw means γ = +1, ccw means γ = −1.
enum class Rotation { cw, ccw };

/// One gear pair i = 1..n and its mesh (the scene's `[[mesh]]` table): the pinion, the gear and
/// the spring along their line of action.
struct GearPair {
  Rotation rotation = Rotation::cw;
  double position_angle = 0.0;  ///< β_i, degrees; 0 on mesh 1
  double pressure_angle = 0.0;  ///< φ_i, normal pressure angle, degrees, in (0, 90)
  double helix_angle = 0.0;     ///< ψ_i, degrees, in (−90, 90), + for a right-handed pinion
  double stiffness = 0.0;       ///< k_m,i, averaged mesh stiffness, N/m, > 0
  GearBody pinion, gear;
  std::vector<TransmissionErrorHarmonic> transmission_error;
};

/// How a counter-shaft is modelled.
enum class ShaftModel { timoshenko, rigid };

/// Counter-shaft i = 1..n−1, joining gear i to pinion i+1 along +X.
struct Countershaft {
  double length = 0.0;         ///< L_s,i, centre of gear i to centre of pinion i+1, m, > 0
  double diameter = 0.0;       ///< m, > 0
  double bore_diameter = 0.0;  ///< m, in [0, diameter)
  ShaftModel model = ShaftModel::timoshenko;
  std::optional<Material> material;  ///< overrides the scene material for this shaft
  int elements = 1;  ///< Timoshenko elements along the shaft (paper: 1), 1..1000
};

/// Engine or load: one torsional inertia on a torsional spring to its gear body.
struct Rotor {
  double inertia = 0.0;              ///< kg m², > 0
  double torsional_stiffness = 0.0;  ///< N m/rad, ≥ 0
};

/// Where the FE model ties the springs of a gear body (rigidly, RBE2-type) to its solid.
enum class CouplingSurface {
  /// Each spring where its physics acts (the default): the bearings, tilt springs and the engine
  /// or load spring on a hub node tied to the bore (the shaft seat) or, on a solid disc, to a
  /// central hub zone (`[fem] hub_radius`); the mesh spring on a mesh node tied to the teeth
  /// (`[fem] mesh_tie`).
  split,
  rim,   ///< every spring on one node tied to the outer cylindrical face
  bore,  ///< every spring on one node tied to the inner cylindrical face (with the shaft interface)
  body   ///< every spring on one node tied to every node of the body: the disc is rigid
};
/// Where a body's mesh node is tied with `coupling_surface = "split"`.
enum class MeshTie {
  rim,    ///< the whole rim (the default)
  patch   ///< the rim faces within ± `patch_pitches` base pitches of the mesh's pitch point P
};
/// How far a generated counter-shaft reaches into its discs.
enum class ShaftEnds {
  midplane,  ///< to the discs' mid-planes (centre to centre, the lumped length): exact masses
  through    ///< through the discs' whole face width: a full-width joint, extra shaft mass
};
/// The cells' geometry on curved faces with P2 elements.
enum class Geometry {
  curved,   ///< second-order cells whose mid-edge nodes lie on the true surface (isoparametric)
  straight  ///< straight-sided cells: every round face a polygon (the mid-edge nodes dropped)
};
/// The `[fem]` table: settings of the 3-D finite-element model (fem/), read and validated with
/// the scene so that a misspelt key stops the run like any other.
struct FemSettings {
  int order = 2;                          ///< polynomial degree of the tetrahedra, 1 or 2
  std::optional<double> element_size;     ///< m, largest edge; default from the geometry
  int curvature_elements = 24;            ///< elements per full circle on curved faces, ≥ 6
  int modes = 30;                         ///< flexible modes to compute, ≥ 1
  CouplingSurface coupling_surface = CouplingSurface::split;
  MeshTie mesh_tie = MeshTie::rim;        ///< with `split`
  double patch_pitches = 1.0;             ///< half-width of a mesh patch in base pitches, > 0
  /// m: with `split`, the radius of the hub zone of a disc without a bore (default a quarter of
  /// its outer radius); a disc with a bore is tied at its bore.
  std::optional<double> hub_radius;
  ShaftEnds shaft_ends = ShaftEnds::midplane;
  Geometry geometry = Geometry::curved;   ///< with order 2 (P1 cells stay straight)
  /// Generated meshes: the element size at the circles where a counter-shaft meets its discs
  /// (re-entrant corners of the solid, whose stress singularity caps the convergence), as a
  /// fraction of the element size, in (0, 1]; 1 grades nothing.
  double corner_refinement = 0.5;
  std::optional<std::string> mesh_file;   ///< an existing mesh, resolved against the scene's folder
};
struct Calibration;  // calibration.hpp

/// The `[effective]` table: factors on the scene's stiffnesses that the lumped model applies and
/// the FE model ignores (effective.hpp, docs/update.md); written by `gearvib update`.
struct Effective {
  std::string origin;  ///< what produced them (free text)
  std::vector<std::pair<std::string, double>> factors;  ///< key path (StiffnessKey) → factor > 0
  bool empty() const { return factors.empty(); }
};

/// A whole transmission as read from a scene file.
struct Scene {
  std::string title;
  Material material;
  Rotor engine, load;
  std::vector<GearPair> meshes;            ///< n ≥ 1 gear pairs (`[[mesh]]`) in the order power flows
  std::vector<Countershaft> countershafts; ///< exactly n − 1
  std::optional<double> modal_ratio;       ///< ζ of every flexible mode, in [0, 1)
  std::optional<double> input_speed_rpm;   ///< pinion-1 shaft speed, rpm, > 0
  FemSettings fem;                         ///< the `[fem]` table (defaults when absent)
  /// What io::read_scene() found valid but implausible (plausibility_issues()), one line each,
  /// "FILE:LINE: sentence": the programs print them as warnings.
  std::vector<std::string> warnings;
  /// `[calibration] stiffness_file`: an FE-calibrated stiffness (calibration.hpp) that replaces
  /// the counter-shafts' and gear bodies' stiffness of the lumped model; none when absent.
  std::shared_ptr<const Calibration> calibration;
  /// `[effective]`: the lumped model's stiffness factors (none when absent).
  Effective effective;
  /// A scene of `[material]` (and `[fem]`) only, for the free elastic bodies of a mesh file
  /// (`gearvib fem --mesh`); it has no meshes, engine or load.
  bool material_only = false;

  /// Number of meshes n.
  int n_meshes() const { return static_cast<int>(meshes.size()); }
};

/// One violated rule of a scene: the key path (`mesh[2].pressure_angle`, 1-based indices) and
/// the whole sentence (`mesh[2].pressure_angle = 95: must lie in (0, 90) degrees`).
struct ValidationIssue {
  std::string key_path;
  std::string sentence;
};

/// Every rule that the scene violates, one per key path, in the order of the file's tables
/// (empty when it is valid). Checks every value's range and finiteness and the consistency
/// between tables (counter-shaft count, bores); a rule that needs another to hold (a bore inside
/// its rim) is checked only once that one holds, and a wrong counter-shaft count stops the
/// checks of the meshes and shafts.
std::vector<ValidationIssue> validation_issues(const Scene& scene);
/// What a valid scene holds that no gearbox has, for a warning: a pinion and gear of unequal
/// modules (pitch radii not in the ratio of their teeth, by more than 1 %).
std::vector<ValidationIssue> plausibility_issues(const Scene& scene);
/// The first of validation_issues(), or nothing when the scene is valid.
std::optional<ValidationIssue> first_validation_issue(const Scene& scene);

/// The sentence of first_validation_issue(), or "" when the scene is valid.
std::string validation_error(const Scene& scene);

/// The radius of a counter-shaft, m.
inline double radius(const Countershaft& shaft) { return 0.5 * shaft.diameter; }

/// The name of every value of a scene enum, as the scene file and the command-line flags spell
/// it: the one table that to_string(), the scene reader and the programs' flags share.
template <typename Enum>
struct EnumNames;
template <>
struct EnumNames<Rotation> {
  static constexpr std::pair<const char*, Rotation> values[] = {{"cw", Rotation::cw}, {"ccw", Rotation::ccw}};
};
template <>
struct EnumNames<ShaftModel> {
  static constexpr std::pair<const char*, ShaftModel> values[] = {{"timoshenko", ShaftModel::timoshenko},
                                                                  {"rigid", ShaftModel::rigid}};
};
template <>
struct EnumNames<ShaftEnds> {
  static constexpr std::pair<const char*, ShaftEnds> values[] = {{"midplane", ShaftEnds::midplane},
                                                                 {"through", ShaftEnds::through}};
};
template <>
struct EnumNames<Geometry> {
  static constexpr std::pair<const char*, Geometry> values[] = {{"curved", Geometry::curved},
                                                                {"straight", Geometry::straight}};
};
template <>
struct EnumNames<CouplingSurface> {
  static constexpr std::pair<const char*, CouplingSurface> values[] = {
      {"split", CouplingSurface::split}, {"rim", CouplingSurface::rim}, {"bore", CouplingSurface::bore},
      {"body", CouplingSurface::body}};
};
template <>
struct EnumNames<MeshTie> {
  static constexpr std::pair<const char*, MeshTie> values[] = {{"rim", MeshTie::rim}, {"patch", MeshTie::patch}};
};

/// The value of `Enum` named `name` (EnumNames), or nothing.
template <typename Enum>
std::optional<Enum> from_string(std::string_view name) {
  for (const auto& [text, value] : EnumNames<Enum>::values)
    if (name == text) return value;
  return std::nullopt;
}
/// Every name of `Enum`, in declaration order.
template <typename Enum>
std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<Enum>::values) out.emplace_back(entry.first);
  return out;
}
/// The name of `value` (EnumNames).
template <typename Enum>
const char* name_of(Enum value) {
  for (const auto& [text, v] : EnumNames<Enum>::values)
    if (v == value) return text;
  return "";
}
/// `"cw"` or `"ccw"`.
inline const char* to_string(Rotation rotation) { return name_of(rotation); }
/// `"timoshenko"` or `"rigid"`.
inline const char* to_string(ShaftModel model) { return name_of(model); }
/// `"midplane"` or `"through"`.
inline const char* to_string(ShaftEnds ends) { return name_of(ends); }
inline const char* to_string(Geometry geometry) { return name_of(geometry); }
/// `"split"`, `"rim"`, `"bore"` or `"body"`.
inline const char* to_string(CouplingSurface surface) { return name_of(surface); }
/// `"rim"` or `"patch"`.
inline const char* to_string(MeshTie tie) { return name_of(tie); }

}  // namespace gearvib::lumped

namespace gearvib::lumped {

/// The scene with every counter-shaft modelled as `model` (a rigid shaft has one element).
Scene with_shaft_model(Scene scene, ShaftModel model);

}  // namespace gearvib::lumped
