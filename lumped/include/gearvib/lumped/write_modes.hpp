#pragma once
/// \file
/// Text, JSON and CSV forms of a modal result.

#include <string>
#include <vector>

#include "gearvib/core/output.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::io {

/// Everything a modes report shows.
struct ModesReport {
  std::string title;   ///< the scene's title
  std::string source;  ///< the scene file
  const lumped::System* system = nullptr;
  const lumped::ModalResult* modes = nullptr;
  const std::vector<lumped::ModeClass>* classes = nullptr;
  int n_rigid_shafts = 0;
};

/// The readable table: a header with the model's size and health, then one line per mode
/// (number, frequency, dominant family and the Table 1 columns).
std::string modes_table(const ModesReport& report);

/// JSON with the keys dofs, coordinates, frequencies_hz, rigid_body_modes, shapes (one
/// mass-normalised array per mode, in `coordinates` order), max_residual, orthogonality_error,
/// status, message, full_coordinates, and per mode its classification (`modes`).
std::string modes_json(const ModesReport& report);

/// CSV, one row per mode: mode, frequency_hz, rigid, dominant, the four energy shares and the
/// four Table 1 columns.
std::string modes_csv(const ModesReport& report);

}  // namespace gearvib::io
