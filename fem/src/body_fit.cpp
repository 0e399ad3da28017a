// The bodies' fitted rigid motions and the fit operator, on one integrator (body_fit.hpp).
#include "body_fit.hpp"

#include <algorithm>
#include <climits>
#include <future>

#include <deal.II/base/quadrature_lib.h>

#include "gearvib/fem/mpi.hpp"
#include "field_pieces.hpp"
#include "mpi_messages.hpp"
#include "mpi_runtime.hpp"
#include "pencil.hpp"
#include "rank_modes.hpp"
#include "row_assembly.hpp"

namespace gearvib::fem {

FitBodies fit_bodies(const Problem& problem) {
  FitBodies b;
  b.body_of_group.assign(problem.mesh.groups.size(), -1);
  for (const auto& m : problem.materials) b.density.push_back(m.density);
  for (std::size_t r = 0; r < problem.references.size(); ++r) {
    b.body_of_group[static_cast<std::size_t>(problem.references[r].group)] = static_cast<int>(r);
    for (int d = 0; d < 3; ++d) b.centres.push_back(problem.references[r].centre(d));
  }
  return b;
}

namespace {

std::vector<unsigned> local_components(const dealii::FESystem<3>& fe) {
  std::vector<unsigned> out(fe.n_dofs_per_cell());
  for (unsigned i = 0; i < out.size(); ++i) out[i] = fe.system_to_component_index(i).first;
  return out;
}

}  // namespace

BodyQuadrature::BodyQuadrature(const Problem& problem, const DofMap& dofs)
    : bodies_(fit_bodies(problem)), fields_(*dofs.fields), local_component_(dofs.local_component) {
  cells_.reserve(dofs.fields->dof_handler.get_triangulation().n_active_cells());
  for (const auto& cell : dofs.fields->dof_handler.active_cell_iterators()) cells_.push_back(cell);
}

BodyQuadrature::BodyQuadrature(FitBodies bodies, const Discretisation& fields, std::vector<Cell> cells)
    : bodies_(std::move(bodies)), fields_(fields), cells_(std::move(cells)), local_component_(local_components(fields.fe)) {}

std::unique_ptr<dealii::FEValues<3>> BodyQuadrature::make_values() const {
  using namespace dealii;
  return std::make_unique<FEValues<3>>(fields_.mapping(), fields_.fe, fields_.quadrature(),
                                       update_values | update_quadrature_points | update_JxW_values);
}

void fit_operator(const BodyQuadrature& quadrature, const DofMap& dofs, Eigen::SparseMatrix<double, Eigen::RowMajor>& g,
                  std::vector<Eigen::Matrix<double, 6, 6>>& gram) {
  using Index = DofMap::Index;
  const unsigned n_local = quadrature.dofs_per_cell();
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
          b[local[i]].noalias() += w * values->shape_value(i, q) * gq->row(quadrature.local_component()[i]).transpose();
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

namespace {

/// The sums of the fit over some cells: per body A = ∫ρ GᵀG and B = ∫ρ Gᵀu (6 × modes), per group
/// the kinetic energy ∫ρ|u|² of each mode.
struct FitSums {
  FitSums(std::size_t bodies, std::size_t groups, int count)
      : a(bodies, Eigen::Matrix<double, 6, 6>::Zero()), b(bodies, Eigen::MatrixXd::Zero(6, count)),
        energy(Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(groups), count)) {}
  std::vector<Eigen::Matrix<double, 6, 6>> a;
  std::vector<Eigen::MatrixXd> b;
  Eigen::MatrixXd energy;

  void add(const FitSums& o) {
    for (std::size_t r = 0; r < a.size(); ++r) a[r] += o.a[r], b[r] += o.b[r];
    energy += o.energy;
  }
  /// Every number, for a reduction over the ranks, in one order.
  template <typename Visit>
  void numbers(Visit&& visit) {
    for (auto& m : a) visit(m.data(), static_cast<int>(m.size()));
    for (auto& m : b) visit(m.data(), static_cast<int>(m.size()));
    visit(energy.data(), static_cast<int>(energy.size()));
  }
};

/// The value in mode j of local coordinate `at` (cell · dofs per cell + i) of `maps`' cells: the sum
/// of weight · values(index, j) over its entries, as AffineConstraints::distribute() sums a
/// constraint line.
double cell_value(const CellMaps& maps, const Eigen::MatrixXd& values, std::size_t at, int j) {
  double u = 0.0;
  for (int e = maps.start[at]; e < maps.start[at + 1]; ++e)
    u += values(maps.index[static_cast<std::size_t>(e)], j) * maps.weight[static_cast<std::size_t>(e)];
  return u;
}

/// The sums over cells [begin, end) of `quadrature`: cell c's local coordinate i moves as
/// Σ weight · values(index, mode) over its entries in `maps` (solved coordinates, or rows of a
/// rank's values).
FitSums sum_cells(const BodyQuadrature& quadrature, const CellMaps& maps, const Eigen::MatrixXd& values, std::size_t begin, std::size_t end) {
  const int count = static_cast<int>(values.cols());
  const unsigned n_local = quadrature.dofs_per_cell();
  const std::vector<unsigned>& component = quadrature.local_component();
  FitSums out(quadrature.bodies(), quadrature.groups(), count);
  const auto fe_values = quadrature.make_values();
  // Each shape function has one component, so u(x_q) = Σ_i N_i(x_q) u_i e_comp(i) is summed
  // row by row (no 3 × dofs shape matrix and no general product per point).
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMatrix u_cell(n_local, count), u_q(3, count);
  Eigen::MatrixXd p_cell(6, n_local);
  int group = -1, r = -1;
  quadrature.integrate(
      begin, end, true, *fe_values,
      [&](std::size_t c, int cell_group, int body) {
        group = cell_group, r = body;
        for (unsigned i = 0; i < n_local; ++i)
          for (int j = 0; j < count; ++j) u_cell(i, j) = cell_value(maps, values, c * n_local + i, j);
        p_cell.setZero();
      },
      [&](unsigned q, double w, const Eigen::Matrix<double, 3, 6>* g) {
        u_q.setZero();
        for (unsigned i = 0; i < n_local; ++i) u_q.row(component[i]) += fe_values->shape_value(i, q) * u_cell.row(i);
        out.energy.row(group) += w * u_q.colwise().squaredNorm();
        if (!g) return;
        out.a[static_cast<std::size_t>(r)].noalias() += w * g->transpose() * *g;
        for (unsigned i = 0; i < n_local; ++i) p_cell.col(i) += (w * fe_values->shape_value(i, q)) * g->row(component[i]).transpose();
      },
      [&](int body) {
        if (body >= 0) out.b[static_cast<std::size_t>(body)].noalias() += p_cell * u_cell;
      });
  return out;
}

/// Two fixed halves on two threads, summed in order: the same sums on every run and any number
/// of cores.
FitSums sum_on_threads(const BodyQuadrature& quadrature, const CellMaps& maps, const Eigen::MatrixXd& values) {
  const std::size_t half = quadrature.cells().size() / 2;
  auto second = std::async(std::launch::async, [&] { return sum_cells(quadrature, maps, values, half, quadrature.cells().size()); });
  FitSums sums = sum_cells(quadrature, maps, values, 0, half);
  sums.add(second.get());
  return sums;
}

template <typename Archive, typename Bodies>
void bodies_fields(Archive& a, Bodies& b) {
  a.array(b.body_of_group), a.array(b.density), a.array(b.centres);
}

/// The sums over a batch of cells (an empty one: zeros), `values` the rows its maps name.
FitSums sum_batch(const FitBodies& bodies, int count, const CellBatch& batch, const Eigen::MatrixXd& values) {
  if (batch.group.empty()) return FitSums(bodies.bodies(), bodies.groups(), count);
  Discretisation fields(batch.order);
  std::vector<BodyQuadrature::Cell> cells = separate_cells(batch, fields);
  const BodyQuadrature quadrature(bodies, fields, std::move(cells));
  return sum_on_threads(quadrature, batch.maps, values);
}

/// The solved coordinates a batch's maps name, once each, ascending: the rows of the values rank 0
/// sends with it.
std::vector<int> rows_named(const CellBatch& batch) {
  std::vector<int> rows = batch.maps.index;
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  return rows;
}

/// The batch's cells as one connected piece of the mesh, with the mode fields of `values` (the rows
/// its maps name) on it; null for a batch without cells.
std::unique_ptr<Discretisation> piece_of_batch(const CellBatch& batch, const Eigen::MatrixXd& values) {
  if (batch.group.empty()) return nullptr;
  auto piece = std::make_unique<Discretisation>(batch.order);
  const auto cells = separate_cells(batch, *piece, true);
  const unsigned n_local = batch.maps.dofs;
  const int count = static_cast<int>(values.cols());
  piece->modes.assign(static_cast<std::size_t>(count), dealii::Vector<double>(piece->dof_handler.n_dofs()));
  std::vector<dealii::types::global_dof_index> local(n_local);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    cells[c]->get_dof_indices(local);
    for (unsigned i = 0; i < n_local; ++i)
      for (int j = 0; j < count; ++j) piece->modes[static_cast<std::size_t>(j)][local[i]] = cell_value(batch.maps, values, c * n_local + i, j);
  }
  return piece;
}

/// Every rank's sums added on rank 0 (the others' are left as they were).
void reduce_onto_rank_0(FitSums& sums) {
  const bool root = mpi_rank() == 0;
  sums.numbers([&](double* data, int size) {
    MPI_Reduce(root ? MPI_IN_PLACE : data, data, size, MPI_DOUBLE, MPI_SUM, 0, solve_communicator());
  });
}

/// A rank's sums over its batch: the batch's maps renumbered onto the rows they name, whose values
/// come from the ranks that keep the modes (rank_modes.hpp), or else in rank 0's message. With
/// `piece`, also the batch's piece of the mode fields.
FitSums sum_rank_batch(const FitBodies& bodies, int count, CellBatch batch, bool kept, std::unique_ptr<Discretisation>* piece) {
  const std::vector<int> rows = rows_named(batch);
  for (int& i : batch.maps.index) i = static_cast<int>(std::lower_bound(rows.begin(), rows.end(), i) - rows.begin());
  Eigen::MatrixXd values;
  if (kept) {
    values = kept_values(rows);
  } else {
    values.resize(static_cast<Eigen::Index>(rows.size()), count);
    Unpack message = receive_message(0, kFitValuesTag);
    std::vector<double> column;
    for (int j = 0; j < count; ++j) {
      message.array(column);
      if (column.size() != rows.size()) throw std::logic_error("fit: mode values of the wrong length");
      values.col(j) = Eigen::Map<const Eigen::VectorXd>(column.data(), static_cast<Eigen::Index>(column.size()));
    }
  }
  if (piece) *piece = piece_of_batch(batch, values);
  return sum_batch(bodies, count, batch, values);
}

/// Rank 0's side of the fit under mpirun: to each rank the bodies and the cells it counted in
/// the assembly, and (for modes rank 0 holds whole, `phi`) the values of the coordinates those
/// cells touch; its own cells' sums; the sum over the ranks. Modes kept on the ranks (`phi` of
/// no rows) reach each rank's cells from the ranks that hold them.
FitSums fit_on_ranks(const FitBodies& bodies, const Pencil& pencil, const Eigen::MatrixXd& phi, std::unique_ptr<Discretisation>* piece) {
  const int count = static_cast<int>(phi.cols());
  const bool kept = phi.rows() == 0 && modes_on_ranks();
  // A rank's values are at most all rows: checked before any rank starts, as no rank may be left
  // waiting in the reduction for a message that is not sent.
  const int n = kept ? kept_modes().firsts.back() : static_cast<int>(phi.rows());
  if (static_cast<long long>(n) * count + count > INT_MAX)
    throw std::runtime_error("the fit's mode values are more than 2^31 numbers per rank: use more ranks or fewer modes");
  Command fit;
  fit.kind = CommandKind::fit, fit.columns = count, fit.which = kept ? 1 : 0, fit.nev = piece ? 1 : 0;
  broadcast_command(fit);
  for (int r = 1; r < mpi_ranks(); ++r) {
    Pack message;
    bodies_fields(message, bodies);
    send_message(message, r, kFitBodiesTag, "the bodies of the fit");
    const CellBatch batch = pencil.counted_cells(r);
    send_cells(batch, r);
    if (kept) continue;
    const std::vector<int> rows = rows_named(batch);
    Pack values;
    values.reals.reserve(rows.size() * static_cast<std::size_t>(count) + static_cast<std::size_t>(count));
    std::vector<double> column(rows.size());
    for (int j = 0; j < count; ++j) {
      for (std::size_t k = 0; k < rows.size(); ++k) column[k] = phi(rows[k], j);
      values.array(column);
    }
    send_message(values, r, kFitValuesTag, "the mode values of rank " + std::to_string(r));
  }
  FitSums sums = [&] {
    if (kept) return sum_rank_batch(bodies, count, pencil.counted_cells(0), true, piece);
    const CellBatch batch = pencil.counted_cells(0);
    if (piece) *piece = piece_of_batch(batch, phi);
    return sum_batch(bodies, count, batch, phi);
  }();
  reduce_onto_rank_0(sums);
  return sums;
}

}  // namespace

std::unique_ptr<Discretisation>& kept_piece() {
  static std::unique_ptr<Discretisation> piece;
  return piece;
}

void fit_on_this_rank(int count, bool kept, bool piece) {
  FitBodies bodies;
  {
    Unpack message = receive_message(0, kFitBodiesTag);
    bodies_fields(message, bodies);
  }
  kept_piece().reset();  // an earlier solve's
  FitSums sums = sum_rank_batch(bodies, count, receive_cells(), kept, piece ? &kept_piece() : nullptr);
  reduce_onto_rank_0(sums);
}

void fit_rigid_motions(const Problem& problem, const DofMap& dofs, const Pencil& pencil, const Eigen::MatrixXd& phi,
                       const Eigen::MatrixXd& extra_values, Solution& s, std::unique_ptr<Discretisation>* piece) {
  const int count = static_cast<int>(phi.cols());
  const std::size_t n_ref = problem.references.size();
  const FitSums sums = [&] {
    if (mpi_ranks() > 1) return fit_on_ranks(fit_bodies(problem), pencil, phi, piece);
    const BodyQuadrature quadrature(problem, dofs);
    return sum_on_threads(quadrature, dofs.cell_maps(), phi);
  }();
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
