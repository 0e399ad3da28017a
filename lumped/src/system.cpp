#include "gearvib/lumped/system.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <map>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace gearvib::lumped {

const char* to_string(Family family) {
  switch (family) {
    case Family::axial: return "axial";
    case Family::transverse: return "transverse";
    case Family::torsional: return "torsional";
    case Family::tilt: return "tilt";
  }
  return "";
}

namespace {

constexpr std::array<const char*, 6> kComponent = {"u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z"};
constexpr std::array<Family, 6> kComponentFamily = {Family::axial,     Family::transverse,
                                                    Family::transverse, Family::torsional,
                                                    Family::tilt,      Family::tilt};

/// One term of U_full[f] = Σ coefficient · U[solved].
struct Term {
  int solved;
  double coefficient;
};

/// Builds the coordinate layout and T, then accumulates element matrices given on full
/// coordinates straight into the solved coordinates (Tᵀ k T, term by term).
class Assembler {
 public:
  explicit Assembler(const GearTrain& train, bool with_meshes = true, bool with_shafts = true)
      : train_(train), with_meshes_(with_meshes), with_shafts_(with_shafts) { layout(); }

  System build() {
    const int n_solved = static_cast<int>(system_.coordinates.size());
    system_.stiffness = Eigen::MatrixXd::Zero(n_solved, n_solved);
    mass_full_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(map_.size()));
    add_bodies();
    add_meshes();
    add_rotors();
    if (with_shafts_) add_shafts();
    system_.mass = reduced_mass();
    std::vector<Eigen::Triplet<double>> triplets;
    for (int f = 0; f < static_cast<int>(map_.size()); ++f)
      for (const Term& t : map_[f]) triplets.emplace_back(f, t.solved, t.coefficient);
    system_.expansion.resize(static_cast<int>(map_.size()), n_solved);
    system_.expansion.setFromTriplets(triplets.begin(), triplets.end());
    system_.constraint_rows.resize(n_rows_, n_solved);
    system_.constraint_rows.setFromTriplets(rows_.begin(), rows_.end());
    // A calibrated structure is one matrix, not spring elements: solve_modes() counts the rigid
    // modes by eigenvalue (an empty matrix, as after set_meshes()).
    if (calibrated()) system_.constraint_rows = Eigen::SparseMatrix<double>();
    return std::move(system_);
  }

 private:
  const GearTrain& train_;
  bool with_meshes_ = true;
  bool with_shafts_ = true;
  System system_;
  std::vector<std::vector<Term>> map_;  // full coordinate → terms in solved coordinates
  std::vector<std::vector<int>> shaft_nodes_;  // per shaft: full offsets of its nodes, gear to pinion
  Eigen::VectorXd mass_full_;  // the diagonal of M on the full coordinates
  std::vector<Eigen::Triplet<double>> rows_;  // System::constraint_rows
  int n_rows_ = 0;

  /// The calibration's structure replaces the shafts, bearings and engine and load springs (not
  /// in assemble_springs(), which the FE model uses).
  bool calibrated() const { return train_.calibration && with_shafts_; }

  /// Records the deformation rows of a spring element with local stiffness k on the full
  /// coordinates `dofs`: the eigenvectors of k with non-zero eigenvalues, mapped through T.
  template <typename Matrix>
  void add_constraint_rows(const std::vector<int>& dofs, const Matrix& k) {
    const int m = static_cast<int>(dofs.size());
    Eigen::MatrixXd local = k;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(local);
    const double top = eig.eigenvalues().cwiseAbs().maxCoeff();
    for (int r = 0; r < m; ++r) {
      if (!(eig.eigenvalues()(r) > 1e-12 * top)) continue;
      std::map<int, double> row;
      for (int a = 0; a < m; ++a)
        for (const Term& t : map_[dofs[a]]) row[t.solved] += t.coefficient * eig.eigenvectors()(a, r);
      for (const auto& [col, value] : row)
        if (value != 0.0) rows_.emplace_back(n_rows_, col, value);
      ++n_rows_;
    }
  }

  /// diag(Tᵀ M T). The quasi-rigid shaft's lever arms are measured from the mass centre of its
  /// two lumped ends, so Tᵀ M T is diagonal; its off-diagonal terms are checked in debug builds.
  Eigen::VectorXd reduced_mass() const {
    Eigen::VectorXd m = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(system_.coordinates.size()));
    for (std::size_t f = 0; f < map_.size(); ++f)
      for (const Term& t : map_[f]) m(t.solved) += t.coefficient * t.coefficient * mass_full_(f);
#ifndef NDEBUG
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(m.size(), m.size());
    for (std::size_t f = 0; f < map_.size(); ++f)
      for (const Term& a : map_[f])
        for (const Term& b : map_[f]) full(a.solved, b.solved) += a.coefficient * b.coefficient * mass_full_(f);
    for (Eigen::Index i = 0; i < m.size(); ++i)
      for (Eigen::Index j = 0; j < m.size(); ++j)
        if (i != j) assert(std::abs(full(i, j)) <= 1e-12 * std::sqrt(m(i) * m(j)));
#endif
    return m;
  }

  int new_solved(const std::string& label, Family family) {
    system_.coordinates.push_back({label, family});
    return static_cast<int>(system_.coordinates.size()) - 1;
  }
  int new_full(const std::string& label, Family family) {
    system_.full_coordinates.push_back({label, family});
    map_.emplace_back();
    return static_cast<int>(map_.size()) - 1;
  }
  /// Six full coordinates `prefix.u_x …`, each its own solved coordinate.
  int add_free_node(const std::string& prefix) {
    const int offset = static_cast<int>(map_.size());
    for (int c = 0; c < 6; ++c) {
      const std::string label = prefix + "." + kComponent[c];
      const int f = new_full(label, kComponentFamily[c]);
      map_[f].push_back({new_solved(label, kComponentFamily[c]), 1.0});
    }
    return offset;
  }

  /// Lever arms of a quasi-rigid shaft from the mass centre of its two lumped end masses.
  std::pair<double, double> lever_arms(int shaft) const {
    const Shaft& s = train_.shafts[shaft];
    const double m1 = train_.bodies[2 * shaft + 1].mass + 0.5 * s.mass();
    const double m2 = train_.bodies[2 * shaft + 2].mass + 0.5 * s.mass();
    return {s.length * m2 / (m1 + m2), s.length * m1 / (m1 + m2)};
  }

  void layout() {
    const int n = train_.n_meshes();
    system_.body_offset.assign(2 * n, -1);
    for (const Body& b : train_.bodies) system_.body_radius.push_back(b.pitch_radius);
    shaft_nodes_.resize(train_.shafts.size());
    system_.engine_index = new_full("engine.theta_x", Family::torsional);
    map_[system_.engine_index].push_back({new_solved("engine.theta_x", Family::torsional), 1.0});
    for (int i = 0; i < n; ++i) {
      const int pinion = 2 * i, gear = 2 * i + 1;
      if (system_.body_offset[pinion] < 0)
        system_.body_offset[pinion] = add_free_node(train_.bodies[pinion].name);
      if (i == n - 1) {
        system_.body_offset[gear] = add_free_node(train_.bodies[gear].name);
        break;
      }
      const Shaft& shaft = train_.shafts[i];
      const std::string name = "countershaft" + std::to_string(i + 1);
      if (shaft.model == ShaftModel::rigid) {
        add_rigid_shaft(i, name);
      } else {
        system_.body_offset[gear] = add_free_node(train_.bodies[gear].name);
        shaft_nodes_[i].push_back(system_.body_offset[gear]);
        for (int k = 1; k < shaft.elements; ++k)
          shaft_nodes_[i].push_back(add_free_node(name + ".node" + std::to_string(k)));
        system_.body_offset[pinion + 2] = add_free_node(train_.bodies[pinion + 2].name);
        shaft_nodes_[i].push_back(system_.body_offset[pinion + 2]);
      }
    }
    system_.load_index = new_full("load.theta_x", Family::torsional);
    map_[system_.load_index].push_back({new_solved("load.theta_x", Family::torsional), 1.0});
  }

  /// U^R_i = {u_xg, θ_xg, u_ys, u_zs, θ_ys, θ_zs, u_xp, θ_xp} and the paper's T_s,i (eqs. 7–8).
  void add_rigid_shaft(int i, const std::string& name) {
    const Body& gear = train_.bodies[2 * i + 1];
    const Body& pinion = train_.bodies[2 * i + 2];
    const int uxg = new_solved(gear.name + ".u_x", Family::axial);
    const int txg = new_solved(gear.name + ".theta_x", Family::torsional);
    const int uys = new_solved(name + ".u_y", Family::transverse);
    const int uzs = new_solved(name + ".u_z", Family::transverse);
    const int tys = new_solved(name + ".theta_y", Family::tilt);
    const int tzs = new_solved(name + ".theta_z", Family::tilt);
    const int uxp = new_solved(pinion.name + ".u_x", Family::axial);
    const int txp = new_solved(pinion.name + ".theta_x", Family::torsional);
    const auto [lsa, lsb] = lever_arms(i);
    const std::array<std::vector<Term>, 6> gear_terms = {
        std::vector<Term>{{uxg, 1.0}}, {{uys, 1.0}, {tzs, -lsa}}, {{uzs, 1.0}, {tys, lsa}},
        {{txg, 1.0}}, {{tys, 1.0}}, {{tzs, 1.0}}};
    const std::array<std::vector<Term>, 6> pinion_terms = {
        std::vector<Term>{{uxp, 1.0}}, {{uys, 1.0}, {tzs, lsb}}, {{uzs, 1.0}, {tys, -lsb}},
        {{txp, 1.0}}, {{tys, 1.0}}, {{tzs, 1.0}}};
    system_.body_offset[2 * i + 1] = static_cast<int>(map_.size());
    for (int c = 0; c < 6; ++c) map_[new_full(gear.name + "." + kComponent[c], kComponentFamily[c])] = gear_terms[c];
    system_.body_offset[2 * i + 2] = static_cast<int>(map_.size());
    for (int c = 0; c < 6; ++c) map_[new_full(pinion.name + "." + kComponent[c], kComponentFamily[c])] = pinion_terms[c];
    shaft_nodes_[i] = {system_.body_offset[2 * i + 1], system_.body_offset[2 * i + 2]};
  }

  /// K += Tᵀ k T for the symmetric positive semi-definite stiffness k of one spring element on
  /// the full coordinates `dofs`, and its deformation rows.
  template <typename Matrix>
  void add_element(const std::vector<int>& dofs, const Matrix& k) {
    add(system_.stiffness, dofs, k);
    add_constraint_rows(dofs, k);
  }

  /// target += Tᵀ k T for a symmetric k on the full coordinates `dofs`.
  template <typename Matrix>
  void add(Eigen::MatrixXd& target, const std::vector<int>& dofs, const Matrix& k) {
    const int m = static_cast<int>(dofs.size());
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const double value = k(a, b);
        if (value == 0.0) continue;
        for (const Term& ta : map_[dofs[a]])
          for (const Term& tb : map_[dofs[b]])
            target(ta.solved, tb.solved) += ta.coefficient * tb.coefficient * value;
      }
  }
  /// K += Tᵀ diag(d) T on the full coordinates `dofs`: one spring per non-zero entry.
  void add_diagonal_stiffness(const std::vector<int>& dofs, const Eigen::VectorXd& d) {
    for (std::size_t a = 0; a < dofs.size(); ++a)
      if (d(a) != 0.0) add_element({dofs[a]}, Eigen::Matrix<double, 1, 1>(d(a)));
  }
  /// M_full += diag(d) on the full coordinates `dofs`.
  void add_mass(const std::vector<int>& dofs, const Eigen::VectorXd& d) {
    for (std::size_t a = 0; a < dofs.size(); ++a) mass_full_(dofs[a]) += d(static_cast<Eigen::Index>(a));
  }
  static std::vector<int> range(int offset, int count) {
    std::vector<int> dofs(count);
    for (int c = 0; c < count; ++c) dofs[c] = offset + c;
    return dofs;
  }

  void add_bodies() {
    for (std::size_t b = 0; b < train_.bodies.size(); ++b) {
      const Body& body = train_.bodies[b];
      const auto dofs = range(system_.body_offset[b], 6);
      Eigen::VectorXd m(6), k(6);
      m << body.mass, body.mass, body.mass, body.inertia;
      k << body.bearing.x, body.bearing.y, body.bearing.z, 0.0, body.bearing.tilt[0],
          body.bearing.tilt[1];
      add_mass(dofs, m);
      if (!calibrated()) add_diagonal_stiffness(dofs, k);  // a calibration's structure holds the bearings
    }
  }

  void add_meshes() {
    for (int i = 0; i < train_.n_meshes(); ++i) {
      const MeshPair& pair = train_.meshes[i];
      system_.mesh_coupling.push_back(pair.coupling);
      system_.mesh_stiffness.push_back(pair.stiffness);
      if (!with_meshes_) continue;
      std::vector<int> dofs = range(system_.body_offset[2 * i], 6);
      const auto gear = range(system_.body_offset[2 * i + 1], 6);
      dofs.insert(dofs.end(), gear.begin(), gear.end());
      add_element(dofs, Eigen::MatrixXd(pair.stiffness * pair.coupling * pair.coupling.transpose()));
    }
  }

  void add_rotor(int rotor_index, int body_theta_x, const Inertia& rotor) {
    Eigen::Matrix2d k;
    k << 1.0, -1.0, -1.0, 1.0;
    if (!calibrated()) add_element({rotor_index, body_theta_x}, Eigen::Matrix2d(rotor.stiffness * k));
    add_mass({rotor_index}, Eigen::VectorXd::Constant(1, rotor.inertia));
  }

  void add_rotors() {
    add_rotor(system_.engine_index, system_.body_offset.front() + 3, train_.engine);
    add_rotor(system_.load_index, system_.body_offset.back() + 3, train_.load);
  }

  void add_shafts() {
    // What the shafts' elements add, for a calibration with inner stations.
    const Eigen::MatrixXd without_shafts = calibrated() ? system_.stiffness : Eigen::MatrixXd();
    for (std::size_t i = 0; i < train_.shafts.size(); ++i) {
      const Shaft& s = train_.shafts[i];
      const auto& nodes = shaft_nodes_[i];
      const double le = s.length / s.elements;
      // Each element gives half its mass to each end node, with the polar inertia of that half
      // and its transverse inertia about its own centroid (docs/model.md).
      const double half = 0.5 * s.density * s.section.area * le;
      const double r2 = s.outer_radius * s.outer_radius + s.inner_radius * s.inner_radius;
      Eigen::VectorXd m(6);
      m << half, half, half, half * r2 / 2.0, half * (3.0 * r2 + 0.25 * le * le) / 12.0,
          half * (3.0 * r2 + 0.25 * le * le) / 12.0;
      for (int e = 0; e < s.elements; ++e) {
        std::vector<int> dofs = range(nodes[e], 6);
        const auto second = range(nodes[e + 1], 6);
        dofs.insert(dofs.end(), second.begin(), second.end());
        add_mass(range(nodes[e], 6), m);
        add_mass(range(nodes[e + 1], 6), m);
        if (calibrated() && s.elements == 1) {
          continue;  // the calibration's structure below
        } else if (s.model == ShaftModel::timoshenko) {
          add_element(dofs, timoshenko_stiffness(s.section, le));
        } else {
          // The paper's K_C: elastic in u_x and θ_x only; bending is taken away by T.
          Eigen::Matrix<double, 12, 12> k = Eigen::Matrix<double, 12, 12>::Zero();
          const double axial = s.section.axial_rigidity() / s.length;
          const double torsion = s.section.torsional_rigidity() / s.length;
          k(0, 0) = k(6, 6) = axial, k(0, 6) = k(6, 0) = -axial;
          k(3, 3) = k(9, 9) = torsion, k(3, 9) = k(9, 3) = -torsion;
          add_element(dofs, k);
        }
      }
    }
    if (calibrated()) add_calibrated_structure(system_.stiffness - without_shafts);
  }

  /// The calibration's structure on the bodies', engine's and load's coordinates. Where shafts
  /// have inner stations, their elements (`shafts`) stay and the structure's difference from what
  /// those elements condense to on the other coordinates is added there: condensed onto them the
  /// structure is the calibration's exactly, and each station keeps its mass and lumped shape.
  void add_calibrated_structure(const Eigen::MatrixXd& shafts) {
    std::vector<int> outer;  // the full coordinates of no inner station, in the calibration's order
    for (int f = 0; f < static_cast<int>(map_.size()); ++f)
      if (system_.full_coordinates[static_cast<std::size_t>(f)].label.find(".node") == std::string::npos) outer.push_back(f);
    const Eigen::MatrixXd& c = train_.calibration->structure;
    if (static_cast<int>(outer.size()) != c.rows())
      throw std::invalid_argument("the calibration has " + std::to_string(c.rows()) + " coordinates, the train " + std::to_string(outer.size()));
    if (outer.size() == map_.size()) return add(system_.stiffness, outer, c);
    // `shafts`: the elements of the shafts with stations (T = I, every calibrated shaft elastic).
    add(system_.stiffness, outer, Eigen::MatrixXd(c - condense(shafts, outer)));
  }
};

}  // namespace

System assemble(const GearTrain& train) { return Assembler(train).build(); }

Eigen::MatrixXd stiffness_without_meshes(const GearTrain& train) {
  return Assembler(train, /*with_meshes=*/false).build().stiffness;
}

System assemble_springs(const GearTrain& train, bool with_meshes) {
  GearTrain bodies_only = train;
  for (Shaft& shaft : bodies_only.shafts) {
    shaft.model = ShaftModel::timoshenko;  // 6 coordinates per body, T = I
    shaft.elements = 1;
  }
  return Assembler(bodies_only, with_meshes, /*with_shafts=*/false).build();
}

Eigen::MatrixXd condense(const Eigen::MatrixXd& k, const std::vector<int>& keep) {
  std::vector<int> inner;
  for (int r = 0; r < k.rows(); ++r)
    if (k(r, r) != 0.0 && std::find(keep.begin(), keep.end(), r) == keep.end()) inner.push_back(r);
  const auto block = [&](const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd b(rows.size(), cols.size());
    for (std::size_t a = 0; a < rows.size(); ++a)
      for (std::size_t c = 0; c < cols.size(); ++c) b(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(c)) = k(rows[a], cols[c]);
    return b;
  };
  if (inner.empty()) return block(keep, keep);
  const Eigen::MatrixXd k_ki = block(keep, inner);
  return block(keep, keep) - k_ki * block(inner, inner).ldlt().solve(k_ki.transpose());
}

Eigen::VectorXd full_mesh_vector(const System& system, int mesh) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(system.n_full_dofs());
  w.segment<6>(system.body_offset[2 * mesh]) = system.mesh_coupling[mesh].head<6>();
  w.segment<6>(system.body_offset[2 * mesh + 1]) = system.mesh_coupling[mesh].tail<6>();
  return w;
}

void set_mesh_springs(System& system, const GearTrain& train) {
  for (int i = 0; i < train.n_meshes(); ++i) {
    system.mesh_coupling[i] = train.meshes[i].coupling;
    system.mesh_stiffness[i] = train.meshes[i].stiffness;
  }
  system.constraint_rows = Eigen::SparseMatrix<double>();
}

void set_meshes(System& system, const Eigen::MatrixXd& base, const GearTrain& train, int leave_out) {
  set_mesh_springs(system, train);
  system.stiffness = base;
  for (int i = 0; i < train.n_meshes(); ++i) {
    if (i == leave_out) continue;
    const Eigen::VectorXd v = system.expansion.transpose() * full_mesh_vector(system, i);
    system.stiffness.noalias() += system.mesh_stiffness[i] * v * v.transpose();
  }
}

Eigen::MatrixXd mesh_deflections(const System& system, const Eigen::MatrixXd& full) {
  const int n = static_cast<int>(system.mesh_coupling.size());
  Eigen::MatrixXd delta(n, full.cols());
  for (int i = 0; i < n; ++i) {
    const auto& w = system.mesh_coupling[i];
    delta.row(i) = w.head<6>().transpose() * full.middleRows(system.body_offset[2 * i], 6) +
                   w.tail<6>().transpose() * full.middleRows(system.body_offset[2 * i + 1], 6);
  }
  return delta;
}

Eigen::MatrixXd expand(const System& system, const Eigen::MatrixXd& shapes) {
  return system.expansion * shapes;
}

}  // namespace gearvib::lumped
