// The pencil (K, M) of the solved coordinates: its assembly and its products (pencil.hpp).
#include "pencil.hpp"

#include <algorithm>
#include <climits>
#include <numeric>

#include <deal.II/base/parallel.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/mpi.hpp"
#include "shifted_factor.hpp"

namespace gearvib::fem {

namespace {

/// The groups' materials, as the assembly takes them.
std::vector<Solid> solids_of(const Problem& problem) {
  std::vector<Solid> solids;
  for (const lumped::Material& m : problem.materials) solids.push_back({m.youngs_modulus, m.poisson_ratio, m.density});
  return solids;
}

/// The springs and inertias of the extra coordinates, as solved entries (symmetric).
void extra_entries(const Problem& problem, const DofMap& dofs, Entries& k, Entries& m) {
  for (int a = 0; a < dofs.n_extra; ++a) {
    const int ra = dofs.extra_row(a);
    for (int b = 0; b < dofs.n_extra; ++b)
      if (problem.extra_stiffness(a, b) != 0.0 || problem.extra_stiffness(b, a) != 0.0) {
        k.row.push_back(ra);
        k.column.push_back(dofs.extra_row(b));
        k.value.push_back(0.5 * (problem.extra_stiffness(a, b) + problem.extra_stiffness(b, a)));
      }
    if (problem.extra_mass(a) != 0.0) m.row.push_back(ra), m.column.push_back(ra), m.value.push_back(problem.extra_mass(a));
  }
}

}  // namespace

/// K and M on the solved coordinates (row_assembly.hpp): on one process all rows from the
/// triangulation, into K_ and M_; under mpirun each rank its own rows, from the cells rank 0
/// sends it (assemble_on_ranks()), straight into the PETSc matrices of ranks_. No process then
/// holds the whole K or M. Then the totals: the bodies' masses and the check of folded cells.
Pencil::Pencil(const Problem& problem, const DofMap& dofs, double sigma, Solution& s)
    : problem_(problem), dofs_(dofs), n_(dofs.n) {
  const CellMaps maps = dofs.cell_maps();
  Entries extra_k, extra_m;
  extra_entries(problem_, dofs_, extra_k, extra_m);
  const std::vector<Solid> solids = solids_of(problem_);
  std::vector<dealii::DoFHandler<3>::active_cell_iterator> cells;
  for (const auto& cell : dofs.fields->dof_handler.active_cell_iterators()) cells.push_back(cell);
  AssembledRows totals;
  const auto keep_totals = [&](const AssembledRows& a) {
    totals.body_mass = a.body_mass;
    totals.folded = a.folded, totals.first_folded = a.first_folded;
    totals.k_norm = a.k_norm, totals.m_norm = a.m_norm, totals.k_entries = a.k_entries;
  };
  if (mpi_ranks() > 1) {
    ranks_ = std::make_unique<SlepcShiftInvert>(dofs.row_split(), sigma, [&](int first, int count) {
      AssembledRows mine = assemble_on_ranks(cells, maps, solids, extra_k, extra_m, first, count, s);
      reduce_totals(mine);
      keep_totals(mine);
      return mine;
    });
  } else {
    std::vector<int> index(cells.size());
    std::iota(index.begin(), index.end(), 0);
    AssembledRows a = assemble_rows(cells, std::vector<char>(cells.size(), 1), index, maps, dofs.fields->mapping(), dofs.fields->fe,
                                    dofs.fields->quadrature(), solids, n_, 0, n_, n_ - dofs.n_extra, extra_k, extra_m);
    keep_totals(a);
    // symmetric: the compressed rows are the compressed columns
    const auto to_matrix = [&](CompressedRows& rows, SpMat& out) {
      out.resize(n_, n_);
      out.resizeNonZeros(static_cast<Eigen::Index>(rows.columns.size()));
      std::copy(rows.pointers.begin(), rows.pointers.end(), out.outerIndexPtr());
      std::copy(rows.columns.begin(), rows.columns.end(), out.innerIndexPtr());
      std::copy(rows.values.begin(), rows.values.end(), out.valuePtr());
      rows = CompressedRows();
    };
    to_matrix(a.k, K_);
    to_matrix(a.m, M_);
  }
  s.body_mass = totals.body_mass;
  k_norm = totals.k_norm, m_norm = totals.m_norm, k_entries = totals.k_entries;
  // check_mesh() tests det J on its own points; this is the solver's quadrature itself.
  if (totals.folded > 0)
    throw io::InputError(problem_.mesh.source + ": " + std::to_string(totals.folded) + " cells have det J <= 0 at a quadrature point of the FE "
                         "integration, the first is cell " + std::to_string(totals.first_folded + 1) + " of physical volume '" +
                         problem_.mesh.groups[static_cast<std::size_t>(problem_.mesh.cell_group[static_cast<std::size_t>(totals.first_folded)])].name + "'");
}

/// Rank 0's part of the assembly under mpirun: each rank gets, as a batch of separate cells, the
/// cells that touch its FE rows (a cell on the interface between two subdomains goes to both);
/// a cell whose coordinates are all tied, to the last rank, which holds the reference
/// coordinates. The others' tied cells reach the reference rows through merge_reference_rows().
/// Each cell counts (its mass, and its entries among the reference coordinates) on the first of
/// its ranks. Rank 0 assembles its own batch as the others do theirs.
AssembledRows Pencil::assemble_on_ranks(const std::vector<dealii::DoFHandler<3>::active_cell_iterator>& cells, const CellMaps& maps,
                                             const std::vector<Solid>& solids, const Entries& extra_k, const Entries& extra_m,
                                        int first, int count, Solution& s) {
  const int ranks = mpi_ranks();
  const unsigned dofs = maps.dofs;
  const std::vector<int> firsts = dofs_.row_split();
  const int reference_first = n_ - dofs_.n_extra;  // the reference and extra coordinates: the last rank's rows
  const auto rank_of = [&](int row) { return rank_of_row(firsts, row); };
  std::vector<std::vector<std::pair<int, char>>> cells_of(static_cast<std::size_t>(ranks));  // (cell, counted here)
  std::vector<int> touched;
  long long shared = 0;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    touched.clear();
    bool tied = false;
    for (int e = maps.start[c * dofs]; e < maps.start[(c + 1) * dofs]; ++e) {
      const int i = maps.index[static_cast<std::size_t>(e)];
      if (i < reference_first)
        touched.push_back(rank_of(i));
      else
        tied = true;
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    if (touched.empty()) touched.push_back(tied ? ranks - 1 : 0);  // tied whole; or clamped whole: no rows, but its mass counts
    for (const int r : touched) cells_of[static_cast<std::size_t>(r)].emplace_back(static_cast<int>(c), r == touched.front());
    shared += touched.size() > 1;
  }
  s.rows_per_rank.clear(), s.cells_per_rank.clear();
  detail = ", on " + std::to_string(ranks) + " MPI ranks (" + (dofs_.subdomain_first.empty() ? "rows split evenly" : "METIS subdomains") +
                     "): rows per rank";
  for (const int rows : rows_of_each_rank(firsts)) {
    s.rows_per_rank.push_back(rows);
    detail += " " + io::with_commas(rows);
  }
  detail += ", cells per rank";
  for (const auto& list : cells_of) {
    s.cells_per_rank.push_back(static_cast<long long>(list.size()));
    detail += " " + io::with_commas(s.cells_per_rank.back());
  }
  s.cells_on_several_ranks = shared;
  detail += " (" + io::with_commas(shared) + " of " + io::with_commas(static_cast<long long>(cells.size())) + " on two or more)";
  counted_.assign(static_cast<std::size_t>(ranks), {});
  for (int r = 0; r < ranks; ++r)
    for (const auto& [c, counted] : cells_of[static_cast<std::size_t>(r)])
      if (counted) counted_[static_cast<std::size_t>(r)].push_back(c);
  const auto batch = [&](int r) {
    CellBatch b = batch_of(cells_of[static_cast<std::size_t>(r)]);
    const auto rows_of_rank = [&](const Entries& all, Entries& into) {
      for (std::size_t p = 0; p < all.row.size(); ++p)
        if (rank_of(all.row[p]) == r) into.row.push_back(all.row[p]), into.column.push_back(all.column[p]), into.value.push_back(all.value[p]);
    };
    rows_of_rank(extra_k, b.extra_k);
    rows_of_rank(extra_m, b.extra_m);
    return b;
  };
  // Every batch within MPI's int counts, or none sent: a rank that got its cells would go on to
  // the collective calls after them and wait there. A bound on the numbers of the batch message
  // (row_assembly.cpp, batch_fields(): its arrays, a length before each, a few scalars; the extra
  // entries are a few hundred).
  for (int r = 1; r < ranks; ++r) {
    const auto& list = cells_of[static_cast<std::size_t>(r)];
    long long entries = 0;
    for (const auto& cell : list) entries += maps.start[(cell.first + 1) * dofs] - maps.start[cell.first * dofs];
    const auto n_cells = static_cast<long long>(list.size());
    const long long ints = 7 * n_cells + n_cells * dofs + entries, reals = 12 * n_cells + (dofs_.fields->curved ? n_cells * dofs : 0) + entries;
    if (std::max(ints, reals) + 2 * static_cast<long long>(extra_k.row.size() + extra_m.row.size() + solids.size()) + 64 > INT_MAX) {
      for (int rest = 1; rest < ranks; ++rest) send_no_cells(rest);
      throw std::runtime_error("the cells of rank " + std::to_string(r) + " are more than 2^31 numbers: use more ranks");
    }
  }
  for (int r = 1; r < ranks; ++r) {
    try {
      send_cells(batch(r), r);
    } catch (const std::runtime_error&) {
      for (int rest = r + 1; rest < ranks; ++rest) send_no_cells(rest);
      throw;
    }
  }
  return assemble_batch(batch(0), n_, first, count);
}


CellBatch Pencil::batch_of(const std::vector<std::pair<int, char>>& list) const {
  CellBatch b;
  b.order = problem_.order;
  b.curved = dofs_.fields->curved != nullptr;
  b.solids = solids_of(problem_);
  b.reference_first = n_ - dofs_.n_extra;
  b.maps.dofs = dofs_.fields->fe.n_dofs_per_cell();
  std::vector<DofMap::Index> local(b.maps.dofs);
  auto cell = dofs_.fields->dof_handler.begin_active();
  int at = 0;
  for (const auto& [c, counted] : list) {
    std::advance(cell, c - at);  // the lists ascend
    at = c;
    b.group.push_back(static_cast<int>(cell->material_id()));
    b.cell_index.push_back(c);
    b.counted.push_back(counted);
    for (unsigned v = 0; v < 4; ++v) {
      for (unsigned d = 0; d < 3; ++d) b.corners.push_back(cell->vertex(v)[d]);
      b.vertices.push_back(static_cast<int>(cell->vertex_index(v)));
    }
    if (b.curved) {
      cell->get_dof_indices(local);
      for (const DofMap::Index i : local) b.positions.push_back(dofs_.fields->positions[i]);
    }
    dofs_.append_cell_map(cell, local, b.maps);
  }
  return b;
}

CellBatch Pencil::counted_cells(int r) const {
  std::vector<std::pair<int, char>> list;
  for (const int c : counted_.at(static_cast<std::size_t>(r))) list.emplace_back(c, 1);
  return batch_of(list);
}

Eigen::MatrixXd Pencil::stiffness_times(const Eigen::MatrixXd& x) const {
  if (ranks_) return ranks_->stiffness_times(x);
  return K_ * x;
}

Eigen::MatrixXd Pencil::mass_times(const Eigen::MatrixXd& x) const {
  if (ranks_) return ranks_->mass_times(x);
  return M_ * x;
}

Pencil::SpMat Pencil::gather(int which) const {
  if (ranks_) return ranks_->gather(which);
  return which == 0 ? K_ : M_;
}

void Pencil::gather_whole() {
  if (!ranks_) return;
  K_ = ranks_->gather(0), M_ = ranks_->gather(1);
  ranks_.reset();
}

ResidualSums Pencil::residual_sums(const Eigen::MatrixXd& phi, const ShiftedFactor& factor) const {
  if (ranks_) return ranks_->residual_sums(phi);  // each rank over its rows of the PETSc copies
  // K and M are symmetric bit for bit (row_assembly.cpp), so row k is column k
  const auto row = [&](int a, Eigen::Index k, const auto& visit) {
    for (SpMat::InnerIterator it(a == 0 ? K_ : M_, k); it; ++it) visit(it.row(), it.value());
  };
  const auto on_threads = [](int groups, const auto& body) {
    dealii::parallel::apply_to_subranges(0, groups, [&](int first, int last) { for (int g = first; g < last; ++g) body(g); }, 1);
  };
  const auto here = [](long double*, int) {};
  const auto solve = [&](const Eigen::MatrixXd& r) -> Eigen::MatrixXd { return factor.solve(r); };
  return fem::residual_sums(ModeRows(phi, 0, n_), row, on_threads, here, solve);
}

}  // namespace gearvib::fem
