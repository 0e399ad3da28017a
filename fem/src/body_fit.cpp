// The bodies' fitted rigid motions and the fit operator, on one integrator (body_fit.hpp).
#include "body_fit.hpp"

#include <future>

#include <deal.II/base/quadrature_lib.h>

namespace gearvib::fem {

BodyQuadrature::BodyQuadrature(const Problem& problem, const DofMap& dofs) : problem_(problem), dofs_(dofs) {
  body_of_group_.assign(problem.mesh.groups.size(), -1);
  for (std::size_t r = 0; r < problem.references.size(); ++r)
    body_of_group_[static_cast<std::size_t>(problem.references[r].group)] = static_cast<int>(r);
  cells_.reserve(dofs.fields->dof_handler.get_triangulation().n_active_cells());
  for (const auto& cell : dofs.fields->dof_handler.active_cell_iterators()) cells_.push_back(cell);
}

std::unique_ptr<dealii::FEValues<3>> BodyQuadrature::make_values() const {
  using namespace dealii;
  return std::make_unique<FEValues<3>>(dofs_.fields->mapping(), dofs_.fields->fe, dofs_.fields->quadrature(),
                                       update_values | update_quadrature_points | update_JxW_values);
}

void fit_operator(const BodyQuadrature& quadrature, const DofMap& dofs, Eigen::SparseMatrix<double, Eigen::RowMajor>& g,
                  std::vector<Eigen::Matrix<double, 6, 6>>& gram) {
  using Index = DofMap::Index;
  const unsigned n_local = dofs.fields->fe.n_dofs_per_cell();
  const std::size_t n_ref = quadrature.bodies();
  gram.assign(n_ref, Eigen::Matrix<double, 6, 6>::Zero());
  std::vector<Eigen::Matrix<double, 6, 1>> b(dofs.n_fe, Eigen::Matrix<double, 6, 1>::Zero());
  std::vector<int> owner(dofs.n_fe, -1);
  std::vector<Index> local(n_local);
  const auto values = quadrature.make_values();
  int r = -1;
  quadrature.integrate(
      0, quadrature.cells().size(), false, *values,
      [&](std::size_t c, int, int body) {
        r = body;
        quadrature.cells()[c]->get_dof_indices(local);
      },
      [&](unsigned q, double w, const Eigen::Matrix<double, 3, 6>* gq) {
        gram[static_cast<std::size_t>(r)].noalias() += w * gq->transpose() * *gq;
        for (unsigned i = 0; i < n_local; ++i) {
          b[local[i]].noalias() += w * values->shape_value(i, q) * gq->row(dofs.local_component[i]).transpose();
          owner[local[i]] = r;
        }
      },
      [](int) {});
  std::vector<Eigen::Triplet<double>> triplets;
  for (Index i = 0; i < dofs.n_fe; ++i) {
    if (owner[i] < 0) continue;
    const Eigen::Matrix<double, 6, 1> f = gram[static_cast<std::size_t>(owner[i])].ldlt().solve(b[i]);
    const int row = 6 * owner[i];
    if (dofs.reduced[i] >= 0) {
      for (int a = 0; a < 6; ++a) triplets.emplace_back(row + a, dofs.reduced[i], f(a));
    } else if (const auto* entries = dofs.constraints.get_constraint_entries(i)) {
      for (const auto& [j, c] : *entries)
        if (dofs.reduced[j] >= 0)
          for (int a = 0; a < 6; ++a) triplets.emplace_back(row + a, dofs.reduced[j], c * f(a));
    }
  }
  g.resize(6 * static_cast<Eigen::Index>(n_ref), dofs.n);
  g.setFromTriplets(triplets.begin(), triplets.end());
}

/// One pass over the cells: each group's kinetic energy ∫ρ|u|² per mode, and for the bodies
/// with a reference node the mass-weighted least-squares rigid motion about their centre.
void fit_rigid_motions(const Problem& problem, const DofMap& dofs, const Eigen::MatrixXd& extra_values, Solution& s) {
  using Index = DofMap::Index;
  const BodyQuadrature quadrature(problem, dofs);
  const auto& modes = dofs.fields->modes;
  const int count = static_cast<int>(modes.size());
  const unsigned n_local = dofs.fields->fe.n_dofs_per_cell();
  const int n_groups = static_cast<int>(problem.mesh.groups.size());
  const std::size_t n_ref = quadrature.bodies();
  // The sums of one run of cells.
  struct Sums {
    std::vector<Eigen::Matrix<double, 6, 6>> a;
    std::vector<Eigen::MatrixXd> b;
    Eigen::MatrixXd energy;
  };
  const auto sum_cells = [&](std::size_t begin, std::size_t end) {
    Sums out{std::vector<Eigen::Matrix<double, 6, 6>>(n_ref, Eigen::Matrix<double, 6, 6>::Zero()),
             std::vector<Eigen::MatrixXd>(n_ref, Eigen::MatrixXd::Zero(6, count)), Eigen::MatrixXd::Zero(n_groups, count)};
    const auto values = quadrature.make_values();
    // Each shape function has one component, so u(x_q) = Σ_i N_i(x_q) u_i e_comp(i) is summed
    // row by row (no 3 × dofs shape matrix and no general product per point).
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMatrix u_cell(n_local, count), u_q(3, count);
    Eigen::MatrixXd p_cell(6, n_local);
    std::vector<Index> local(n_local);
    int group = -1, r = -1;
    quadrature.integrate(
        begin, end, true, *values,
        [&](std::size_t c, int cell_group, int body) {
          group = cell_group, r = body;
          quadrature.cells()[c]->get_dof_indices(local);
          for (unsigned i = 0; i < n_local; ++i)
            for (int j = 0; j < count; ++j) u_cell(i, j) = modes[static_cast<std::size_t>(j)][local[i]];
          p_cell.setZero();
        },
        [&](unsigned q, double w, const Eigen::Matrix<double, 3, 6>* g) {
          u_q.setZero();
          for (unsigned i = 0; i < n_local; ++i) u_q.row(dofs.local_component[i]) += values->shape_value(i, q) * u_cell.row(i);
          out.energy.row(group) += w * u_q.colwise().squaredNorm();
          if (!g) return;
          out.a[static_cast<std::size_t>(r)].noalias() += w * g->transpose() * *g;
          for (unsigned i = 0; i < n_local; ++i) p_cell.col(i) += (w * values->shape_value(i, q)) * g->row(dofs.local_component[i]).transpose();
        },
        [&](int body) {
          if (body >= 0) out.b[static_cast<std::size_t>(body)].noalias() += p_cell * u_cell;
        });
    return out;
  };
  // Two fixed halves, summed in order: the same sums on every run and any number of cores.
  const std::size_t half = quadrature.cells().size() / 2;
  auto second = std::async(std::launch::async, sum_cells, half, quadrature.cells().size());
  Sums sums = sum_cells(0, half);
  const Sums rest = second.get();
  for (std::size_t r = 0; r < n_ref; ++r) sums.a[r] += rest.a[r], sums.b[r] += rest.b[r];
  sums.energy += rest.energy;
  const std::vector<Eigen::Matrix<double, 6, 6>>& a = sums.a;
  const std::vector<Eigen::MatrixXd>& b = sums.b;
  const Eigen::MatrixXd& energy = sums.energy;
  s.group_energy = energy;
  for (const ReferenceNode& ref : problem.references) s.reference_group.push_back(ref.group);
  s.body_rigidity = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_ref), count);
  for (std::size_t r = 0; r < n_ref; ++r) {
    const Eigen::MatrixXd x = a[r].ldlt().solve(b[r]);
    s.fitted.middleRows(problem.references[r].offset, 6) = x;
    // The share of the body's kinetic energy that its fitted rigid motion carries.
    const int group = problem.references[r].group;
    for (int j = 0; j < count; ++j) {
      const double body = energy(group, j);
      s.body_rigidity(static_cast<Eigen::Index>(r), j) = body > 0.0 ? (x.col(j).transpose() * a[r] * x.col(j))(0, 0) / body : 1.0;
    }
  }
  // Shares of the total kinetic energy (φᵀMφ = 1 includes the engine and load inertias).
  for (int j = 0; j < count; ++j) {
    double total = energy.col(j).sum();
    for (int e = 0; e < dofs.n_extra; ++e) total += problem.extra_mass(e) * extra_values(e, j) * extra_values(e, j);
    if (total > 0.0) s.group_energy.col(j) /= total;
  }
}

}  // namespace gearvib::fem
