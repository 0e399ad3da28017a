#pragma once
/// \file
/// The Campbell (interference) diagram of a gear train: its natural frequencies against the
/// input speed, with the mesh-frequency harmonics k·f_m,j(speed) of every mesh j drawn over
/// them, and where they cross. The lumped model has no speed-dependent terms (no gyroscopic
/// coupling), so each natural frequency is a horizontal line; a crossing is a speed at which a
/// harmonic of a mesh excites a mode, and its weight is the share of that mode's strain energy
/// stored in that mesh (a mode that does not load the mesh is hardly excited by it).
#include <vector>

#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::lumped {

/// One speed at which harmonic `harmonic` of mesh `mesh` meets mode `mode`.
struct CampbellCrossing {
  double rpm = 0.0;          ///< input (pinion-1 shaft) speed
  int mode = 0;              ///< 0-based, rigid-body modes counted (as ModalResult)
  double frequency_hz = 0.0; ///< the mode's
  int mesh = 0;              ///< 0-based
  int harmonic = 1;
  double mesh_energy_share = 0.0;  ///< of the mode's strain energy in that mesh (ModeClass)
};

struct Campbell {
  double from_rpm = 0.0, to_rpm = 0.0;
  std::vector<int> harmonics;
  /// Mesh frequency of mesh j per input rpm, Hz/rpm: N_p,j × (its shaft speed / input speed) / 60.
  std::vector<double> mesh_hz_per_rpm;
  /// The flexible modes up to the highest harmonic's frequency at to_rpm (× 1.1): indices
  /// (rigid counted) and frequencies.
  std::vector<int> modes;
  std::vector<double> frequencies_hz;
  std::vector<CampbellCrossing> crossings;  ///< by speed, then mode
  /// The top of the diagram: 1.15 × the highest of `frequencies_hz`, or the highest harmonic's
  /// frequency at to_rpm (× 1.1) when that is lower.
  double max_hz = 0.0;
};

/// The diagram over [from_rpm, to_rpm] (0 ≤ from < to) for the given harmonics (each ≥ 1).
/// Throws io::InputError naming `CampbellOptions::…` on a bad range or harmonic.
Campbell campbell(const Scene& scene, const ModalResult& modes, const std::vector<ModeClass>& classes,
                  double from_rpm, double to_rpm, const std::vector<int>& harmonics);

}  // namespace gearvib::lumped
