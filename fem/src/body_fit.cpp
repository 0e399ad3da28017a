// The bodies' fitted rigid motions and the fit operator, on one integrator (body_fit.hpp).
#include "body_fit.hpp"

#include <algorithm>
#include <climits>
#include <future>
#include <map>

#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi.templates.h>
#include <deal.II/base/quadrature_lib.h>

#include "gearvib/fem/mpi.hpp"
#include "field_pieces.hpp"
#include "mpi_messages.hpp"
#include "mpi_runtime.hpp"
#include "rank_dofs.hpp"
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

/// A batch's maps renumbered onto the rows they name (rows_named()), whose values come from the
/// ranks that keep the modes (rank_modes.hpp): those values.
Eigen::MatrixXd values_of_batch(CellBatch& batch) {
  const std::vector<int> rows = rows_named(batch);
  for (int& i : batch.maps.index) i = static_cast<int>(std::lower_bound(rows.begin(), rows.end(), i) - rows.begin());
  return kept_values(rows);
}

/// A rank's sums over the cells it counts (RankDofs::batch()), from the modes kept on the ranks.
/// With `piece`, also the batch's piece of the mode fields.
FitSums sum_rank_batch(const FitBodies& bodies, int count, std::unique_ptr<Discretisation>* piece) {
  CellBatch batch = rank_dofs()->batch(false);
  const Eigen::MatrixXd values = values_of_batch(batch);
  if (piece) *piece = piece_of_batch(batch, values);
  return sum_batch(bodies, count, batch, values);
}

/// Rank 0's side of the fit under mpirun: the bodies to every rank; its own cells' sums; the sum
/// over the ranks. Each rank integrates the cells it counts, with the values of the modes kept on
/// the ranks.
FitSums fit_on_ranks(const FitBodies& bodies, int count, std::unique_ptr<Discretisation>* piece) {
  Command fit;
  fit.kind = CommandKind::fit, fit.columns = count, fit.nev = piece ? 1 : 0;
  broadcast_command(fit);
  for (int r = 1; r < mpi_ranks(); ++r) {
    Pack message;
    bodies_fields(message, bodies);
    send_message(message, r, kFitBodiesTag, "the bodies of the fit");
  }
  FitSums sums = sum_rank_batch(bodies, count, piece);
  reduce_onto_rank_0(sums);
  return sums;
}

/// The cells of a batch in the order of `order` ((batch, cell) pairs), in one batch whose maps
/// name the rows of the batches' values stacked (`offset`: the first row of each batch's).
CellBatch joined(const std::vector<CellBatch>& batches, const std::vector<std::pair<std::size_t, std::size_t>>& order,
                 const std::vector<int>& offset) {
  CellBatch whole;
  whole.order = batches[0].order, whole.curved = batches[0].curved, whole.solids = batches[0].solids;
  whole.maps.dofs = batches[0].maps.dofs;
  const unsigned dofs = whole.maps.dofs;
  const auto copy = [](const auto& from, std::size_t first, std::size_t count, auto& to) {
    to.insert(to.end(), from.begin() + static_cast<std::ptrdiff_t>(first), from.begin() + static_cast<std::ptrdiff_t>(first + count));
  };
  for (const auto& [b, c] : order) {
    const CellBatch& from = batches[b];
    whole.group.push_back(from.group[c]), whole.cell_index.push_back(from.cell_index[c]), whole.counted.push_back(1);
    copy(from.corners, 12 * c, 12, whole.corners);
    copy(from.vertices, 4 * c, 4, whole.vertices);
    if (whole.curved) copy(from.positions, dofs * c, dofs, whole.positions);
    for (unsigned i = 0; i < dofs; ++i) {
      for (int e = from.maps.start[c * dofs + i]; e < from.maps.start[c * dofs + i + 1]; ++e) {
        whole.maps.index.push_back(offset[b] + from.maps.index[static_cast<std::size_t>(e)]);
        whole.maps.weight.push_back(from.maps.weight[static_cast<std::size_t>(e)]);
      }
      whole.maps.start.push_back(static_cast<int>(whole.maps.index.size()));
    }
  }
  return whole;
}

}  // namespace

std::unique_ptr<Discretisation>& kept_piece() {
  static std::unique_ptr<Discretisation> piece;
  return piece;
}

void fit_on_this_rank(int count, bool piece) {
  FitBodies bodies;
  {
    Unpack message = receive_message(0, kFitBodiesTag);
    bodies_fields(message, bodies);
  }
  kept_piece().reset();  // an earlier solve's
  FitSums sums = sum_rank_batch(bodies, count, piece ? &kept_piece() : nullptr);
  reduce_onto_rank_0(sums);
}

std::unique_ptr<Discretisation> gather_fields(int count) {
  Command gather;
  gather.kind = CommandKind::gather_fields, gather.columns = count;
  broadcast_command(gather);
  // every rank's counted cells (each cell of the mesh on one) with the values their maps name
  std::vector<CellBatch> batches;
  std::vector<int> offset;
  batches.push_back(rank_dofs()->batch(false));
  Eigen::MatrixXd all = values_of_batch(batches.back());
  offset.push_back(0);
  for (int r = 1; r < mpi_ranks(); ++r) {
    batches.push_back(receive_cells(r));
    Unpack message = receive_message(r, kFitValuesTag);
    const auto rows = static_cast<Eigen::Index>(rows_named(batches.back()).size());
    offset.push_back(static_cast<int>(all.rows()));
    all.conservativeResize(all.rows() + rows, Eigen::NoChange);
    std::vector<double> column;
    for (int j = 0; j < count; ++j) {
      message.array(column);
      if (static_cast<Eigen::Index>(column.size()) != rows) throw std::logic_error("gather_fields: mode values of the wrong length");
      all.col(j).tail(rows) = Eigen::Map<const Eigen::VectorXd>(column.data(), rows);
    }
  }
  std::vector<std::pair<int, std::pair<std::size_t, std::size_t>>> cells;  // (mesh cell, (batch, cell))
  for (std::size_t b = 0; b < batches.size(); ++b)
    for (std::size_t c = 0; c < batches[b].cell_index.size(); ++c) cells.push_back({batches[b].cell_index[c], {b, c}});
  std::sort(cells.begin(), cells.end());
  std::vector<std::pair<std::size_t, std::size_t>> order;
  for (const auto& cell : cells) order.push_back(cell.second);
  const CellBatch whole = joined(batches, order, offset);
  batches.clear();
  return piece_of_batch(whole, all);
}

void gather_fields_on_this_rank() {
  CellBatch batch = rank_dofs()->batch(false);
  const Eigen::MatrixXd values = values_of_batch(batch);  // its maps now name the rows of `values`
  send_cells(batch, 0);
  Pack message;
  std::vector<double> column(static_cast<std::size_t>(values.rows()));
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    Eigen::Map<Eigen::VectorXd>(column.data(), values.rows()) = values.col(j);
    message.array(column);
  }
  send_message(message, 0, kFitValuesTag, "the mode values of rank " + std::to_string(mpi_rank()));
}

namespace {

/// This rank's part of fit_operator() under mpirun (`g` on rank 0 only).
void fit_operator_here(const FitBodies& bodies, Eigen::SparseMatrix<double, Eigen::RowMajor>& g, std::vector<Eigen::Matrix<double, 6, 6>>& gram) {
  using Index = dealii::types::global_dof_index;
  const RankDofs& dofs = *rank_dofs();
  const MPI_Comm comm = solve_communicator();
  std::vector<Index> coordinate;
  const CellBatch batch = dofs.batch(false, &coordinate);
  const std::size_t n_ref = bodies.bodies();
  gram.assign(n_ref, Eigen::Matrix<double, 6, 6>::Zero());
  // per coordinate this rank sees: ∫ρ φ_i Gᵀ over its counted cells, and the last of them (by
  // mesh cell) with its body, as on one process
  struct Integral {
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    int cell = -1, body = -1;
  };
  std::vector<Integral> seen(dofs.n_seen());
  if (!batch.group.empty()) {
    Discretisation fields(batch.order);
    std::vector<BodyQuadrature::Cell> cells = separate_cells(batch, fields);
    const BodyQuadrature quadrature(bodies, fields, std::move(cells));
    const auto values = quadrature.make_values();
    const unsigned n_local = quadrature.dofs_per_cell();
    std::size_t cell = 0;
    int r = -1;
    quadrature.integrate(
        0, quadrature.cells().size(), false, *values, [&](std::size_t c, int, int body) { cell = c, r = body; },
        [&](unsigned q, double w, const Eigen::Matrix<double, 3, 6>* gq) {
          gram[static_cast<std::size_t>(r)].noalias() += w * gq->transpose() * *gq;
          for (unsigned i = 0; i < n_local; ++i) {
            Integral& e = seen[dofs.seen_at(coordinate[cell * n_local + i])];
            e.b.noalias() += w * values->shape_value(i, q) * gq->row(quadrature.local_component()[i]).transpose();
            e.cell = batch.cell_index[cell], e.body = r;
          }
        },
        [](int) {});
  }
  // the integrals of the others' coordinates to their owners: (coordinate, cell, body, b)
  std::map<unsigned, std::vector<double>> to_owner;
  for (std::size_t at = 0; at < seen.size(); ++at) {
    const Index i = dofs.seen_coordinate(at);
    const int owner = dofs.owner(i);
    if (seen[at].cell < 0 || owner == mpi_rank()) continue;
    std::vector<double>& out = to_owner[static_cast<unsigned>(owner)];
    out.insert(out.end(), {static_cast<double>(i), static_cast<double>(seen[at].cell), static_cast<double>(seen[at].body)});
    out.insert(out.end(), seen[at].b.data(), seen[at].b.data() + 6);
  }
  for (const auto& [from, list] : dealii::Utilities::MPI::some_to_some(comm, to_owner))
    for (std::size_t k = 0; k + 8 < list.size(); k += 9) {
      Integral& e = seen[dofs.seen_at(static_cast<Index>(list[k]))];
      e.b += Eigen::Map<const Eigen::Matrix<double, 6, 1>>(&list[k + 3]);
      if (static_cast<int>(list[k + 1]) > e.cell) e.cell = static_cast<int>(list[k + 1]), e.body = static_cast<int>(list[k + 2]);
    }
  for (auto& a : gram) dealii::Utilities::MPI::sum(dealii::ArrayView<const double>(a.data(), 36), comm, dealii::ArrayView<double>(a.data(), 36));
  // each owner's entries of F
  std::vector<int> rows, columns;
  std::vector<double> entries;
  CellMaps map;
  for (std::size_t at = 0; at < seen.size(); ++at) {
    const Index i = dofs.seen_coordinate(at);
    if (seen[at].body < 0 || dofs.owner(i) != mpi_rank()) continue;
    const Eigen::Matrix<double, 6, 1> f = gram[static_cast<std::size_t>(seen[at].body)].ldlt().solve(seen[at].b);
    map = CellMaps();
    dofs.append_map(i, map);
    for (std::size_t e = 0; e < map.index.size(); ++e)
      for (int a = 0; a < 6; ++a) rows.push_back(6 * seen[at].body + a), columns.push_back(map.index[e]), entries.push_back(map.weight[e] * f(a));
  }
  const bool root = mpi_rank() == 0;
  std::vector<std::vector<int>> r = dealii::Utilities::MPI::gather(comm, rows, 0), c = dealii::Utilities::MPI::gather(comm, columns, 0);
  std::vector<std::vector<double>> v = dealii::Utilities::MPI::gather(comm, entries, 0);
  if (!root) return;
  std::vector<Eigen::Triplet<double>> triplets;
  for (std::size_t k = 0; k < r.size(); ++k)
    for (std::size_t e = 0; e < r[k].size(); ++e) triplets.emplace_back(r[k][e], c[k][e], v[k][e]);
  g.resize(6 * static_cast<Eigen::Index>(n_ref), dofs.n);
  g.setFromTriplets(triplets.begin(), triplets.end());
}

}  // namespace

void fit_operator(const Problem& problem, const DofMap* whole, Eigen::SparseMatrix<double, Eigen::RowMajor>& g,
                  std::vector<Eigen::Matrix<double, 6, 6>>& gram) {
  if (whole) return fit_operator(BodyQuadrature(problem, *whole), *whole, g, gram);
  Command start;
  start.kind = CommandKind::fit_operator;
  broadcast_command(start);
  const FitBodies bodies = fit_bodies(problem);
  for (int r = 1; r < mpi_ranks(); ++r) {
    Pack message;
    bodies_fields(message, bodies);
    send_message(message, r, kFitBodiesTag, "the bodies of the fit");
  }
  fit_operator_here(bodies, g, gram);
}

void fit_operator_on_this_rank() {
  FitBodies bodies;
  {
    Unpack message = receive_message(0, kFitBodiesTag);
    bodies_fields(message, bodies);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> g;
  std::vector<Eigen::Matrix<double, 6, 6>> gram;
  fit_operator_here(bodies, g, gram);
}

void fit_rigid_motions(const Problem& problem, const DofMap* whole, const Eigen::MatrixXd& phi, const Eigen::MatrixXd& extra_values,
                       Solution& s, std::unique_ptr<Discretisation>* piece) {
  const int count = static_cast<int>(phi.cols());
  const std::size_t n_ref = problem.references.size();
  const FitSums sums = [&] {
    if (!whole) return fit_on_ranks(fit_bodies(problem), count, piece);
    const BodyQuadrature quadrature(problem, *whole);
    return sum_on_threads(quadrature, whole->cell_maps(), phi);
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
    for (int e = 0; e < static_cast<int>(problem.extra.size()); ++e) total += problem.extra_mass(e) * extra_values(e, j) * extra_values(e, j);
    if (total > 0.0) s.group_energy.col(j) /= total;
  }
}

}  // namespace gearvib::fem
