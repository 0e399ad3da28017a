#pragma once
/// \file
/// Classification of flexible modes in the form of the paper's Table 1.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::lumped {

/// Options of classify_modes().
struct ClassifyOptions {
  /// An entry takes part when it reaches this fraction of the mode's largest gear-body entry.
  double participation = 0.1;
  /// Compare rotations as arc lengths r·θ (r = the body's pitch radius), so that the threshold
  /// means the same for translations and rotations; false compares raw entries (the paper's).
  bool arc_length = true;
  /// The dominant family must hold at least this share of the mode's kinetic energy, else the
  /// mode is `coupled`.
  double dominant_share = 0.6;
};

/// One gear pair location taking part in a motion family.
struct Participation {
  int location = 0;           ///< mesh number i, 1-based
  bool out_of_phase = false;  ///< pinion and gear entries of opposite sign
};

/// The classification of one mode.
struct ModeClass {
  bool rigid = false;
  /// Per family (axial u_x, transverse u_y/u_z, torsional θ_x, tilt θ_y/θ_z): the locations.
  std::array<std::vector<Participation>, 4> locations;
  /// Share of the mode's kinetic energy in each family (engine, load and shaft coordinates
  /// included); sums to 1.
  std::array<double, 4> energy_share{{0.0, 0.0, 0.0, 0.0}};
  /// Per mesh i: δ_i of the mass-normalised mode, and the share k_m,i δ_i² / ω² of the mode's
  /// strain energy stored in that mesh (0 for rigid-body modes).
  std::vector<double> mesh_deflection;
  std::vector<double> mesh_energy_share;
  /// The family holding at least ClassifyOptions::dominant_share of the kinetic energy; none
  /// for a rigid-body mode and for a coupled one.
  std::optional<Family> dominant;
  /// `torsional`, `transverse`, `axial`, `tilt` (the dominant family), `coupled` or `rigid`.
  const char* dominant_name() const { return rigid ? "rigid" : dominant ? to_string(*dominant) : "coupled"; }
};

/// Classifies every mode of `modes` (solved from `system`). A gear pair location i takes part
/// in a family when the largest entry of pinion i or gear i in that family reaches
/// `participation` × the largest gear-body entry of the mode (full coordinates, U = TΦ); the
/// pair is out of phase when the dot product of the pinion's and the gear's family entries is
/// negative (entries of opposite sign).
std::vector<ModeClass> classify_modes(const System& system, const ModalResult& modes,
                                      const ClassifyOptions& options = {});

/// The meshes holding at least `min_share` of a mode's strain energy, with the sign of δ_i:
/// `1:+62% 2:-38%`.
std::string format_mesh_energy(const ModeClass& mode, double min_share = 0.05);

/// Table 1 text of a location list: `1, (2), 3` with out-of-phase locations in brackets.
std::string format_locations(const std::vector<Participation>& locations);

}  // namespace gearvib::lumped
