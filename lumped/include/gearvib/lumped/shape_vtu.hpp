#pragma once
/// \file
/// The lumped model's mode shapes as solids ParaView opens beside the FE model's: every gear body
/// an annular disc and every counter-shaft a tube, in the FE's own layout, displaced as the
/// lumped model moves them (io::lumped_displacement()).

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gearvib/core/vtk.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::io {

/// The bodies and counter-shafts of `train` as hexahedra (wedges round a solid disc's axis),
/// 32 around, a counter-shaft 8 along its length; cell data `body` numbers them as
/// train_outline() does (the bodies, then the counter-shafts), as the FE's VTU numbers its
/// bodies. No point data yet.
VtuGrid lumped_solids(const lumped::GearTrain& train);

/// The displacement of every point of `grid` (lumped_solids() of `train`) in the full-coordinate
/// shape `full` of `system`.
std::vector<std::array<double, 3>> lumped_grid_displacement(const VtuGrid& grid, const lumped::GearTrain& train,
                                                            const lumped::System& system, const Eigen::VectorXd& full);

}  // namespace gearvib::io
