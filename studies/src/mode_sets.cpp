#include "gearvib/studies/mode_sets.hpp"

#include <map>
#include <string>

namespace gearvib::studies {

compare::ModeSet lumped_mode_set(const lumped::System& system, const lumped::ModalResult& modes,
                                 const std::vector<lumped::Coordinate>& coordinates) {
  const Eigen::MatrixXd full = lumped::expand(system, modes.shapes);
  std::map<std::string, int> row_of;
  for (int r = 0; r < system.n_full_dofs(); ++r) row_of[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
  compare::ModeSet set;
  set.frequencies_hz = modes.frequencies_hz;
  set.n_rigid = modes.n_rigid;
  set.shapes.resize(static_cast<Eigen::Index>(coordinates.size()), full.cols());
  for (std::size_t r = 0; r < coordinates.size(); ++r)
    set.shapes.row(static_cast<Eigen::Index>(r)) = full.row(row_of.at(coordinates[r].label));
  return set;
}

compare::ModeSet fe_mode_set(const fem::Solution& fe) {
  compare::ModeSet set;
  set.frequencies_hz = fe.frequencies_hz;
  set.shapes = fe.fitted;
  set.n_rigid = fe.n_rigid;
  if (fe.body_rigidity.rows() > 0 && fe.body_rigidity.cols() == fe.n_modes())
    set.rigidity = fe.body_rigidity.colwise().minCoeff().transpose();
  return set;
}

compare::ModeSet flexible_modes(const compare::ModeSet& set) {
  compare::ModeSet s;
  s.frequencies_hz = set.frequencies_hz.tail(set.frequencies_hz.size() - set.n_rigid);
  s.shapes = set.shapes.rightCols(set.shapes.cols() - set.n_rigid);
  if (set.rigidity.size() == set.shapes.cols()) s.rigidity = set.rigidity.tail(set.rigidity.size() - set.n_rigid);
  return s;
}

}  // namespace gearvib::studies
