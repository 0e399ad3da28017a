#pragma once
/// \file
/// Both models' modes as compare::ModeSet on common coordinates.
#include <vector>

#include "gearvib/compare/correlate.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::studies {

/// The lumped modes (rigid-body modes included) on `coordinates`, a subset of the full
/// coordinates named by label (the FE model's: no inner shaft nodes), expanded with T.
/// Throws std::out_of_range when a label is not a full coordinate of `system`.
compare::ModeSet lumped_mode_set(const lumped::System& system, const lumped::ModalResult& modes,
                                 const std::vector<lumped::Coordinate>& coordinates);
/// The FE modes as their fitted body motions (Solution::coordinates), rigid-body modes included,
/// each with its gear bodies' least rigidity (Solution::body_rigidity).
compare::ModeSet fe_mode_set(const fem::Solution& fe);
/// The flexible modes of `set` alone (n_rigid = 0).
compare::ModeSet flexible_modes(const compare::ModeSet& set);

}  // namespace gearvib::studies
