#include "gearvib/studies/attribution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include <Eigen/Dense>

#include "gearvib/studies/mode_sets.hpp"

namespace gearvib::studies {

namespace {

using Kind = Component::Kind;

/// The rows of the full coordinates of `system` by label.
std::map<std::string, int> full_rows(const lumped::System& system) {
  std::map<std::string, int> rows;
  for (int r = 0; r < system.n_full_dofs(); ++r) rows[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
  return rows;
}

std::vector<int> range(int offset, int count) {
  std::vector<int> r(static_cast<std::size_t>(count));
  for (int c = 0; c < count; ++c) r[static_cast<std::size_t>(c)] = offset + c;
  return r;
}

/// target(rows, rows) += k.
void add(Eigen::MatrixXd& target, const std::vector<int>& rows, const Eigen::MatrixXd& k) {
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = 0; b < rows.size(); ++b) target(rows[a], rows[b]) += k(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
}

Eigen::MatrixXd block(const Eigen::MatrixXd& k, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd b(rows.size(), cols.size());
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t c = 0; c < cols.size(); ++c) b(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(c)) = k(rows[a], cols[c]);
  return b;
}

/// The paper model's stiffness, component by component, on its full coordinates.
class Components {
 public:
  Components(const lumped::GearTrain& train, const lumped::System& system)
      : train_(train), system_(system), n_(system.n_full_dofs()), rows_(full_rows(system)) {}

  Eigen::MatrixXd zero() const { return Eigen::MatrixXd::Zero(n_, n_); }

  Eigen::MatrixXd bearings(std::size_t b) const {
    Eigen::MatrixXd k = zero();
    const auto& s = train_.bodies[b].bearing;
    const double d[6] = {s.x, s.y, s.z, 0.0, s.tilt[0], s.tilt[1]};
    for (int c = 0; c < 6; ++c) k(system_.body_offset[b] + c, system_.body_offset[b] + c) = d[c];
    return k;
  }
  /// The engine spring (body 0) or the load spring (the last body); zero for the other bodies.
  Eigen::MatrixXd rotor_spring(std::size_t b) const {
    Eigen::MatrixXd k = zero();
    const bool engine = b == 0, load = b + 1 == train_.bodies.size();
    if (!engine && !load) return k;
    const int rotor = engine ? system_.engine_index : system_.load_index;
    const double s = engine ? train_.engine.stiffness : train_.load.stiffness;
    const int theta = system_.body_offset[b] + 3;
    k(rotor, rotor) += s, k(theta, theta) += s, k(rotor, theta) -= s, k(theta, rotor) -= s;
    return k;
  }
  Eigen::MatrixXd mesh(int i) const {
    const Eigen::VectorXd w = lumped::full_mesh_vector(system_, i);
    return system_.mesh_stiffness[static_cast<std::size_t>(i)] * w * w.transpose();
  }
  /// The shaft's full coordinates, gear end first, inner stations between.
  std::vector<int> shaft_nodes(std::size_t i) const {
    std::vector<int> nodes{system_.body_offset[2 * i + 1]};
    const auto& s = train_.shafts[i];
    for (int k = 1; s.model == lumped::ShaftModel::timoshenko && k < s.elements; ++k)
      nodes.push_back(rows_.at("countershaft" + std::to_string(i + 1) + ".node" + std::to_string(k) + ".u_x"));
    nodes.push_back(system_.body_offset[2 * i + 2]);
    return nodes;
  }
  /// A Timoshenko shaft's elements; a quasi-rigid one's axial and torsion springs (its rigid
  /// link is T's).
  Eigen::MatrixXd shaft(std::size_t i) const {
    Eigen::MatrixXd k = zero();
    const auto& s = train_.shafts[i];
    const auto nodes = shaft_nodes(i);
    if (s.model == lumped::ShaftModel::rigid) {
      const double axial = s.section.axial_rigidity() / s.length;
      const double torsion = s.section.torsional_rigidity() / s.length;
      for (const auto& [c, v] : {std::pair<int, double>{0, axial}, {3, torsion}}) {
        const int a = nodes.front() + c, b = nodes.back() + c;
        k(a, a) += v, k(b, b) += v, k(a, b) -= v, k(b, a) -= v;
      }
      return k;
    }
    const Eigen::MatrixXd element = lumped::timoshenko_stiffness(s.section, s.length / s.elements);
    for (std::size_t e = 0; e + 1 < nodes.size(); ++e) {
      std::vector<int> dofs = range(nodes[e], 6);
      const auto second = range(nodes[e + 1], 6);
      dofs.insert(dofs.end(), second.begin(), second.end());
      add(k, dofs, element);
    }
    return k;
  }

 private:
  const lumped::GearTrain& train_;
  const lumped::System& system_;
  int n_;
  std::map<std::string, int> rows_;  // full coordinates by label
};

/// The 12 rows of a shaft's two bodies among `labels` (the FE's fitted coordinates).
std::vector<int> body_rows(const std::vector<lumped::Coordinate>& labels, const std::vector<std::string>& bodies) {
  static const char* const kParts[6] = {"u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z"};
  std::map<std::string, int> index;
  for (std::size_t r = 0; r < labels.size(); ++r) index[labels[r].label] = static_cast<int>(r);
  std::vector<int> rows;
  for (const auto& body : bodies)
    for (const char* part : kParts) rows.push_back(index.at(body + "." + part));
  return rows;
}

/// Every stiffness substitution of the comparison, and the paper model's K on its full
/// coordinates as the sum of its components (checked against the assembled K).
std::vector<ComponentSubstitution> substitutions(const AttributionInput& in, Eigen::MatrixXd& total) {
  const lumped::GearTrain& train = *in.train;
  const lumped::System& system = *in.system;
  const Components parts(train, system);
  std::vector<ComponentSubstitution> out;
  total = parts.zero();
  // Counter-shafts: the FE shaft between its bodies (the solids' structure on their hub nodes).
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    ComponentSubstitution c;
    c.component = countershaft_component(static_cast<int>(i));
    c.lumped = parts.shaft(i);
    total += c.lumped;
    const auto& bodies = std::vector<std::string>{train.bodies[2 * i + 1].name, train.bodies[2 * i + 2].name};
    const std::vector<int> fe_rows = body_rows(in.fe->coordinates, bodies);
    const Eigen::MatrixXd s = block(*in.solids, fe_rows, fe_rows);
    std::vector<int> ends = range(system.body_offset[2 * i + 1], 6);
    for (int r : range(system.body_offset[2 * i + 2], 6)) ends.push_back(r);
    c.rows = ends;
    if (train.shafts[i].model == lumped::ShaftModel::rigid) {
      c.fe = parts.zero();
      add(c.fe, ends, s);
      c.unlocked_shaft = static_cast<int>(i);
      c.lumped_rigid = true;
    } else {  // the stations keep the lumped shape; condensed onto the bodies it is the FE's
      c.fe = c.lumped;
      add(c.fe, ends, Eigen::MatrixXd(s - lumped::condense(c.lumped, ends)));
    }
    out.push_back(std::move(c));
  }
  // Meshes: k_eff (v·u)² with the FE's path from the bodies to the teeth.
  for (int i = 0; i < train.n_meshes(); ++i) {
    ComponentSubstitution c;
    c.component = mesh_component(i);
    c.lumped = parts.mesh(i);
    total += c.lumped;
    const auto& pair = train.meshes[static_cast<std::size_t>(i)];
    const auto [v, k_eff] = lumped::calibrated_mesh(*in.calibration, i, pair.coupling, pair.pitch_point,
                                                    train.bodies[2 * static_cast<std::size_t>(i)].centre,
                                                    train.bodies[2 * static_cast<std::size_t>(i) + 1].centre, pair.stiffness);
    std::vector<int> dofs = range(system.body_offset[2 * static_cast<std::size_t>(i)], 6);
    for (int r : range(system.body_offset[2 * static_cast<std::size_t>(i) + 1], 6)) dofs.push_back(r);
    c.fe = parts.zero();
    add(c.fe, dofs, Eigen::MatrixXd(k_eff * v * v.transpose()));
    out.push_back(std::move(c));
  }
  // Bodies: what acts on each hub (bearings, engine or load spring, an elastic shaft's end)
  // through the disc between the hub node and the body's fitted motion:
  // A − A E (I + C A_bb)⁻¹ C Eᵀ A, E the body's coordinates, C its hub compliance.
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const Eigen::MatrixXd bearings = parts.bearings(b), spring = parts.rotor_spring(b);
    total += bearings + spring;
    if (in.fe->hub_compliance.size() != train.bodies.size()) continue;
    ComponentSubstitution c;
    c.component = body_component(Kind::hub_path, static_cast<int>(b), train.bodies[b].name);
    c.lumped = bearings + spring;
    for (std::size_t i = 0; i < train.shafts.size(); ++i)
      if ((b == 2 * i + 1 || b == 2 * i + 2) && train.shafts[i].model == lumped::ShaftModel::timoshenko) c.lumped += out[i].lumped;
    const std::vector<int> e = range(system.body_offset[b], 6);
    const Eigen::MatrixXd a_e = block(c.lumped, range(0, static_cast<int>(c.lumped.rows())), e);  // A E
    const Eigen::Matrix<double, 6, 6>& compliance = in.fe->hub_compliance[b];
    const Eigen::MatrixXd a_bb = block(c.lumped, e, e);
    const Eigen::MatrixXd s = (Eigen::MatrixXd::Identity(6, 6) + compliance * a_bb).partialPivLu().solve(compliance);
    c.fe = c.lumped - a_e * s * a_e.transpose();
    c.fe = (0.5 * (c.fe + c.fe.transpose())).eval();
    c.rows = e, c.others_held = true;  // what the body sees at its hub, in series with the disc
    out.push_back(std::move(c));
  }
  const Eigen::MatrixXd reduced = Eigen::MatrixXd(system.expansion.transpose() * total * system.expansion);
  if ((reduced - system.stiffness).norm() > 1e-10 * system.stiffness.norm())
    throw std::logic_error("attribute(): the lumped components do not add up to the lumped stiffness");
  return out;
}

/// φᵀFφ / φᵀLφ of a substitution on its coordinates; none where the lumped component is rigid
/// or the mode leaves it (almost) unloaded.
std::optional<double> ratio_along(const ComponentSubstitution& c, const Eigen::VectorXd& phi, double total_energy) {
  if (c.lumped_rigid) return std::nullopt;
  double l = 0.0, f = 0.0;
  if (c.rows.empty()) {
    l = phi.dot(c.lumped * phi), f = phi.dot(c.fe * phi);
  } else {
    Eigen::VectorXd p(static_cast<Eigen::Index>(c.rows.size()));
    for (std::size_t a = 0; a < c.rows.size(); ++a) p(static_cast<Eigen::Index>(a)) = phi(c.rows[a]);
    const auto on_rows = [&](const Eigen::MatrixXd& k) { return c.others_held ? block(k, c.rows, c.rows) : lumped::condense(k, c.rows); };
    l = p.dot(on_rows(c.lumped) * p), f = p.dot(on_rows(c.fe) * p);
  }
  if (!(l > 1e-9 * total_energy)) return std::nullopt;
  return f / l;
}

/// The flexible-mode partners of the paper modes in a re-solved model, by shape.
class Follower {
 public:
  explicit Follower(const AttributionInput& in)
      : in_(in), paper_(lumped_mode_set(*in.system, *in.modes, in.fe->coordinates)), fe_(fe_mode_set(*in.fe)) {}

  /// Per paper flexible mode the frequency of its partner in `system` (NaN none); with `judge`,
  /// that model correlated with the FE as the paper's is.
  std::vector<double> follow(const lumped::System& system, int& solves, compare::Correlation* judge = nullptr,
                             std::vector<int>* partner = nullptr) const {
    ++solves;
    std::vector<double> f(static_cast<std::size_t>(paper_.frequencies_hz.size() - paper_.n_rigid),
                          std::numeric_limits<double>::quiet_NaN());
    const lumped::ModalResult modes = lumped::solve_modes(system, in_.options);
    if (modes.status == Status::failed) return f;
    const compare::ModeSet set = lumped_mode_set(system, modes, in_.fe->coordinates);
    if (judge) *judge = compare::correlate(set, fe_, *in_.weight, in_.criteria);
    const compare::ModePairing match = compare::pair_modes(paper_, set, *in_.weight, following(in_.criteria.cluster_gap));
    if (partner) partner->assign(f.size(), -1);
    for (std::size_t j = 0; j < f.size() && j < match.partner.size(); ++j) {
      if (match.partner[j] < 0) continue;
      // A partner a decade away in frequency is a shape coincidence, not the same mode.
      const double ratio = set.frequencies_hz(set.n_rigid + match.partner[j]) / paper_.frequencies_hz(paper_.n_rigid + static_cast<Eigen::Index>(j));
      if (!(ratio > 0.1 && ratio < 10.0)) continue;
      f[j] = set.frequencies_hz(set.n_rigid + match.partner[j]);
      if (partner) (*partner)[j] = match.partner[j];
    }
    return f;
  }

 private:
  const AttributionInput& in_;
  compare::ModeSet paper_, fe_;
};

}  // namespace

std::vector<StiffnessComparison> bearing_path_stiffness(const lumped::GearTrain& train, const fem::Solution& fe) {
  std::vector<StiffnessComparison> out;
  if (fe.hub_compliance.size() != train.bodies.size()) return out;
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const auto& s = train.bodies[b].bearing;
    Eigen::Matrix<double, 6, 1> d;
    d << s.x, s.y, s.z, 0.0, s.tilt[0], s.tilt[1];
    const Eigen::Matrix<double, 6, 6> k = d.asDiagonal();
    const Eigen::Matrix<double, 6, 6>& c = fe.hub_compliance[b];
    const Eigen::Matrix<double, 6, 6> path = k - k * (Eigen::Matrix<double, 6, 6>::Identity() + c * k).partialPivLu().solve(c) * k;
    const Component component = body_component(Kind::bearings_of_body, static_cast<int>(b), train.bodies[b].name);
    for (const auto& [direction, first, second] : {std::tuple<Direction, int, int>{Direction::axial, 0, 0}, {Direction::radial, 1, 2},
                                                   {Direction::tilt, 4, 5}}) {
      const double lumped = 0.5 * (d(first) + d(second));
      if (lumped <= 0.0) continue;
      const double value = 0.5 * (path(first, first) + path(second, second));
      out.push_back({component, direction, lumped, value, value / lumped});
    }
  }
  return out;
}

Attribution attribute(const AttributionInput& in, const std::vector<double>& delta_stiffness) {
  const auto t0 = std::chrono::steady_clock::now();
  Attribution out;
  Eigen::MatrixXd total;
  out.substitutions = substitutions(in, total);
  const Follower follower(in);
  const compare::Correlation& c = *in.correlation;
  const lumped::System& paper = *in.system;
  // The paper model with quasi-rigid shaft i elastic (one element), for the substitutions that
  // replace its rigid link.
  std::map<int, lumped::System> unlocked;
  for (const auto& s : out.substitutions)
    if (s.unlocked_shaft >= 0) {
      lumped::GearTrain t = *in.train;
      t.shafts[static_cast<std::size_t>(s.unlocked_shaft)].model = lumped::ShaftModel::timoshenko;
      t.shafts[static_cast<std::size_t>(s.unlocked_shaft)].elements = 1;
      unlocked.emplace(s.unlocked_shaft, lumped::assemble(t));
    }
  std::vector<std::vector<double>> followed;  // per substitution, per paper flexible mode
  for (const auto& s : out.substitutions) {
    lumped::System system = s.unlocked_shaft >= 0 ? unlocked.at(s.unlocked_shaft) : paper;
    const Eigen::MatrixXd k = total - s.lumped + s.fe;
    system.stiffness = Eigen::MatrixXd(system.expansion.transpose() * k * system.expansion);
    system.stiffness = (0.5 * (system.stiffness + system.stiffness.transpose())).eval();
    system.constraint_rows = Eigen::SparseMatrix<double>();  // rigid modes counted by eigenvalue
    followed.push_back(follower.follow(system, out.solves));
  }
  // Each Timoshenko counter-shaft with its mass at more stations.
  std::vector<std::pair<int, int>> refined;  // (shaft, elements)
  std::vector<std::vector<double>> refined_f;
  for (std::size_t i = 0; i < in.train->shafts.size(); ++i) {
    const auto& s = in.train->shafts[i];
    if (s.model != lumped::ShaftModel::timoshenko) continue;
    lumped::GearTrain t = *in.train;
    t.shafts[i].elements = std::max(8, 2 * s.elements);
    refined.emplace_back(static_cast<int>(i), t.shafts[i].elements);
    compare::Correlation judged;
    std::vector<int> partner;
    refined_f.push_back(follower.follow(lumped::assemble(t), out.solves, &judged, &partner));
    ShaftRefinement r{countershaft_component(static_cast<int>(i)), t.shafts[i].elements};
    std::map<int, int> fe_of;  // refined flexible mode → its FE partner
    for (const auto& p : judged.pairs) r.passed += p.pass, r.paired += p.fe >= 0, ++r.judged, fe_of[p.lumped] = p.fe;
    // The paper's modes without an FE partner whose refined mode has one.
    for (const auto& p : c.pairs) {
      if (p.fe >= 0) continue;
      const int q = partner[static_cast<std::size_t>(p.lumped)];
      if (q >= 0 && fe_of.count(q) && fe_of[q] >= 0) r.finds_partner.push_back(p.lumped);
    }
    out.refinements.push_back(r);
  }
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    const auto& pair = c.pairs[k];
    out.pairs.emplace_back();
    ModeAttribution& a = out.pairs.back();
    const int mode = in.modes->n_rigid + pair.lumped;
    const double f_paper = in.modes->frequencies_hz(mode), f_fe = pair.fe_hz;
    // Without an FE partner only the refinements, as a fraction of f_paper.
    const double reference = pair.fe >= 0 ? f_fe : f_paper;
    for (std::size_t r = 0; r < refined.size(); ++r)
      a.mass_distribution.push_back({countershaft_component(refined[r].first), std::nullopt,
                                     (f_paper - refined_f[r][static_cast<std::size_t>(pair.lumped)]) / reference, refined[r].second});
    if (pair.fe < 0) continue;
    const Eigen::VectorXd phi = lumped::expand(paper, in.modes->shapes.col(mode));
    const double energy = phi.dot(total * phi);
    double sum = 0.0;
    for (std::size_t s = 0; s < out.substitutions.size(); ++s) {
      const auto& sub = out.substitutions[s];
      const double f = followed[s][static_cast<std::size_t>(pair.lumped)];
      ComponentDelta d{sub.component, ratio_along(sub, phi, energy), (f_paper - f) / f_fe, 0};
      if (d.delta == d.delta) sum += d.delta;
      a.stiffness.push_back(d);
    }
    std::stable_sort(a.stiffness.begin(), a.stiffness.end(), [](const ComponentDelta& x, const ComponentDelta& y) {
      const double ax = x.delta == x.delta ? std::abs(x.delta) : -1.0, ay = y.delta == y.delta ? std::abs(y.delta) : -1.0;
      return ax > ay;
    });
    if (k < delta_stiffness.size()) a.interaction = delta_stiffness[k] - sum;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace gearvib::studies
