#pragma once
/// \file
/// Numerical-health warnings of both models' solves, against the tolerances of their options.
#include <string>
#include <vector>

#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/modes.hpp"

namespace gearvib::studies {

/// The lumped solve's residual or M-orthogonality above `options.accuracy_tolerance`, and
/// frequencies keeping fewer than `options.min_digits` digits; one sentence each.
std::vector<std::string> lumped_health_warnings(const lumped::ModalResult& modes,
                                                const lumped::ModalOptions& options = {});
/// An FE solve's residual or orthogonality above the tolerances it was solved with
/// (Solution::residual_tolerance, orthogonality_tolerance), a status other than success, and a
/// rigid-body count other than the structure's.
/// With `used` ≥ 0 only the first `used` modes (rigid-body modes counted) are judged on their claimed digits and
/// residual: the modes a study uses, not the ones computed above its band.
std::vector<std::string> fe_health_warnings(const fem::Solution& fe, int used = -1);

}  // namespace gearvib::studies
