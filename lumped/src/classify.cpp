#include "gearvib/lumped/classify.hpp"

#include <cmath>

namespace gearvib::lumped {

namespace {

/// The entries of one body in one family (components 0..5 of the body), arc-length scaled.
Eigen::VectorXd family_entries(const Eigen::VectorXd& full, int offset, int family, double radius) {
  switch (family) {
    case 0: return full.segment(offset + 0, 1);
    case 1: return full.segment(offset + 1, 2);
    case 2: return radius * full.segment(offset + 3, 1);
    default: return radius * full.segment(offset + 4, 2);
  }
}

}  // namespace

std::string format_locations(const std::vector<Participation>& locations) {
  std::string text;
  for (const auto& p : locations) {
    if (!text.empty()) text += ", ";
    text += p.out_of_phase ? "(" + std::to_string(p.location) + ")" : std::to_string(p.location);
  }
  return text;
}

std::string format_mesh_energy(const ModeClass& mode, double min_share) {
  std::string text;
  for (std::size_t i = 0; i < mode.mesh_energy_share.size(); ++i) {
    const double share = mode.mesh_energy_share[i];
    if (share < min_share) continue;
    if (!text.empty()) text += ' ';
    text += std::to_string(i + 1) + (mode.mesh_deflection[i] < 0.0 ? ":-" : ":+") +
            std::to_string(static_cast<int>(std::lround(100.0 * share))) + "%";
  }
  return text;
}

std::vector<ModeClass> classify_modes(const System& system, const ModalResult& modes,
                                      const ClassifyOptions& options) {
  const int n_modes = modes.n_modes();
  const int n_bodies = static_cast<int>(system.body_offset.size());
  const Eigen::MatrixXd full = expand(system, modes.shapes);
  const Eigen::MatrixXd delta = mesh_deflections(system, full);
  std::vector<ModeClass> classes(n_modes);
  for (int r = 0; r < n_modes; ++r) {
    ModeClass& c = classes[r];
    const Eigen::VectorXd phi = modes.shapes.col(r);
    // Kinetic-energy shares on the solved coordinates (M diagonal, φᵀMφ = 1).
    double total = 0.0;
    for (int j = 0; j < system.n_dofs(); ++j) {
      const double e = system.mass(j) * phi(j) * phi(j);
      c.energy_share[static_cast<int>(system.coordinates[j].family)] += e;
      total += e;
    }
    if (total > 0.0)
      for (double& s : c.energy_share) s /= total;
    c.mesh_deflection.resize(delta.rows());
    c.mesh_energy_share.assign(delta.rows(), 0.0);
    for (Eigen::Index i = 0; i < delta.rows(); ++i) {
      c.mesh_deflection[i] = delta(i, r);
      if (!modes.is_rigid(r))
        c.mesh_energy_share[i] = system.mesh_stiffness[i] * delta(i, r) * delta(i, r) / modes.eigenvalues(r);
    }
    if (modes.is_rigid(r)) {
      c.rigid = true;
      continue;
    }
    int best = 0;
    for (int f = 1; f < 4; ++f)
      if (c.energy_share[f] > c.energy_share[best]) best = f;
    if (c.energy_share[best] >= options.dominant_share) c.dominant = static_cast<Family>(best);

    const Eigen::VectorXd u = full.col(r);
    auto radius = [&](int b) { return options.arc_length ? system.body_radius[b] : 1.0; };
    double largest = 0.0;
    for (int b = 0; b < n_bodies; ++b)
      for (int f = 0; f < 4; ++f)
        largest = std::max(largest, family_entries(u, system.body_offset[b], f, radius(b))
                                        .cwiseAbs()
                                        .maxCoeff());
    if (largest == 0.0) continue;
    const double noise = 1e-3 * largest;  // below this an entry's sign means nothing
    for (int i = 0; i < n_bodies / 2; ++i) {
      for (int f = 0; f < 4; ++f) {
        Eigen::VectorXd p = family_entries(u, system.body_offset[2 * i], f, radius(2 * i));
        Eigen::VectorXd g = family_entries(u, system.body_offset[2 * i + 1], f, radius(2 * i + 1));
        const double peak = std::max(p.cwiseAbs().maxCoeff(), g.cwiseAbs().maxCoeff());
        if (peak < options.participation * largest) continue;
        for (int k = 0; k < p.size(); ++k) {
          if (std::abs(p(k)) < noise) p(k) = 0.0;
          if (std::abs(g(k)) < noise) g(k) = 0.0;
        }
        c.locations[f].push_back({i + 1, p.dot(g) < 0.0});
      }
    }
  }
  return classes;
}

}  // namespace gearvib::lumped
