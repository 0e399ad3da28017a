#include "gearvib/studies/diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/layout.hpp"

namespace gearvib::studies {

void DiagnosisOptions::validate() const {
  const auto share = [](double v, const char* field) {
    io::require(v >= 0.0 && v <= 1.0, "DiagnosisOptions", field, io::format_number(v), "must lie in [0, 1]");
  };
  share(energy_share, "energy_share");
  share(rigidity, "rigidity");
  share(shaft_share, "shaft_share");
}

std::string explain_fe_mode(const fem::Solution& fe, int mode, const DiagnosisOptions& o, const lumped::Scene* scene) {
  // The body holding most of the kinetic energy, and whether it moves rigidly.
  int top = 0;
  fe.group_energy.col(mode).maxCoeff(&top);
  const std::string& group = fe.group_names[static_cast<std::size_t>(top)];
  const std::string name = fem::group_label(group);  // as the lumped model's sentences name it
  const double share = fe.group_energy(top, mode);
  // The least rigid gear body among those that carry a fair share of the energy.
  int soft = -1;
  double rigidity = 1.0;
  for (int r = 0; r < fe.body_rigidity.rows(); ++r) {
    const int g = fe.reference_group[static_cast<std::size_t>(r)];
    if (fe.group_energy(g, mode) < o.energy_share) continue;
    if (fe.body_rigidity(r, mode) < rigidity) rigidity = fe.body_rigidity(r, mode), soft = g;
  }
  if (soft >= 0 && rigidity < o.rigidity)
    return fem::group_label(fe.group_names[static_cast<std::size_t>(soft)]) + " deforms: only " + io::percent(rigidity) +
           " of its kinetic energy is rigid-body motion (a hub, web or disc mode the rigid gear body cannot have)";
  // the counter-shaft whose solid that body is (the layout names the groups, fem::shaft_group_name)
  int shaft = -1;
  for (int i = 0; i < static_cast<int>(fe.group_names.size()); ++i)
    if (group == fem::shaft_group_name(i)) shaft = i;
  if (shaft >= 0 && share > o.shaft_share) {
    std::string lumped_model;
    if (scene && static_cast<std::size_t>(shaft) < scene->countershafts.size()) {
      const auto& s = scene->countershafts[static_cast<std::size_t>(shaft)];
      lumped_model = s.model == lumped::ShaftModel::rigid
                         ? " (the lumped model makes this shaft quasi-rigid: it cannot bend)"
                         : " (the lumped model: a Timoshenko beam of " + std::to_string(s.elements) + " element" +
                               (s.elements > 1 ? "s" : "") + ")";
    }
    return name + " holds " + io::percent(share) + " of the kinetic energy" + lumped_model;
  }
  // The rigidity of the body holding most energy, when it is a gear body.
  for (int r = 0; r < fe.body_rigidity.rows(); ++r)
    if (fe.reference_group[static_cast<std::size_t>(r)] == top)
      return name + " holds " + io::percent(share) + " of the kinetic energy and moves rigidly (" +
             io::percent(fe.body_rigidity(r, mode)) + " of it rigid-body motion)";
  return name + " holds " + io::percent(share) + " of the kinetic energy";
}

std::string where_shapes_differ(const Eigen::VectorXd& lumped, const Eigen::VectorXd& fe, const Eigen::MatrixXd& w,
                                const std::vector<lumped::Coordinate>& labels) {
  Eigen::VectorXd a = lumped / std::sqrt(lumped.dot(w * lumped));
  Eigen::VectorXd b = fe / std::sqrt(std::max(fe.dot(w * fe), 1e-300));
  if (a.dot(w * b) < 0.0) b = -b;
  const Eigen::VectorXd d = a - b;
  std::map<std::string, std::pair<double, double>> share;  // body → (translations, rotations)
  double total = 0.0;
  for (int r = 0; r < d.size(); ++r) {
    const std::string& label = labels[static_cast<std::size_t>(r)].label;
    const auto dot = label.find('.');
    const double e = w(r, r) * d(r) * d(r);
    total += e;
    auto& s = share[label.substr(0, dot)];
    const lumped::Family family = labels[static_cast<std::size_t>(r)].family;
    (family == lumped::Family::torsional || family == lumped::Family::tilt ? s.second : s.first) += e;
  }
  std::string best;
  double best_share = -1.0;
  bool rotations = false;
  for (const auto& [body, e] : share)
    if (e.first + e.second > best_share) best = body, best_share = e.first + e.second, rotations = e.second > e.first;
  return "the shapes differ most at " + best + " (" + io::percent(total > 0 ? best_share / total : 0.0) +
         " of the difference, in its " + (rotations ? "rotations" : "translations") + ")";
}

}  // namespace gearvib::studies
