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

std::vector<Solid> solids_of(const Problem& problem) {
  std::vector<Solid> solids;
  for (const lumped::Material& m : problem.materials) solids.push_back({m.youngs_modulus, m.poisson_ratio, m.density});
  return solids;
}

void extra_entries(const Problem& problem, int first_row, Entries& k, Entries& m) {
  const auto n_extra = static_cast<int>(problem.extra.size());
  for (int a = 0; a < n_extra; ++a) {
    for (int b = 0; b < n_extra; ++b)
      if (problem.extra_stiffness(a, b) != 0.0 || problem.extra_stiffness(b, a) != 0.0) {
        k.row.push_back(first_row + a);
        k.column.push_back(first_row + b);
        k.value.push_back(0.5 * (problem.extra_stiffness(a, b) + problem.extra_stiffness(b, a)));
      }
    if (problem.extra_mass(a) != 0.0) m.row.push_back(first_row + a), m.column.push_back(first_row + a), m.value.push_back(problem.extra_mass(a));
  }
}

/// K and M on the solved coordinates (row_assembly.hpp), all rows from the triangulation, into K_
/// and M_; then the totals.
Pencil::Pencil(const Problem& problem, const DofMap& dofs, Solution& s) : problem_(problem), n_(dofs.n) {
  const CellMaps maps = dofs.cell_maps();
  Entries extra_k, extra_m;
  extra_entries(problem_, dofs.extra_row(0), extra_k, extra_m);
  std::vector<dealii::DoFHandler<3>::active_cell_iterator> cells;
  for (const auto& cell : dofs.fields->dof_handler.active_cell_iterators()) cells.push_back(cell);
  std::vector<int> index(cells.size());
  std::iota(index.begin(), index.end(), 0);
  AssembledRows a = assemble_rows(cells, std::vector<char>(cells.size(), 1), index, maps, dofs.fields->mapping(), dofs.fields->fe,
                                  dofs.fields->quadrature(), solids_of(problem_), n_, 0, n_, n_ - dofs.n_extra, extra_k, extra_m);
  keep_totals(a, s);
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

/// Under mpirun: every rank assembles its own rows from the cells of its part that touch them
/// (RankDofs::batch()), straight into the PETSc matrices of ranks_, with PETSc's copies set up for
/// the shift `sigma`. No process then holds the whole K or M.
Pencil::Pencil(const Problem& problem, const RankDofs& dofs, double sigma, Solution& s) : problem_(problem), n_(dofs.n) {
  const int ranks = mpi_ranks();
  AssembledRows totals;
  ranks_ = std::make_unique<SlepcShiftInvert>(dofs.firsts, sigma, [&](int first, int count) {
    totals = assemble_batch(dofs.batch(true), n_, first, count);
    reduce_totals(totals);
    return totals;
  });
  s.rows_per_rank = dofs.rows_per_rank;
  s.cells_per_rank = dofs.cells_per_rank;
  s.cells_on_several_ranks = dofs.cells_on_several_ranks;
  detail = ", on " + std::to_string(ranks) + " MPI ranks (METIS subdomains): rows per rank";
  for (const int rows : s.rows_per_rank) detail += " " + io::with_commas(rows);
  detail += ", cells per rank";
  for (const long long cells : s.cells_per_rank) detail += " " + io::with_commas(cells);
  detail += " (" + io::with_commas(s.cells_on_several_ranks) + " of " + io::with_commas(problem_.mesh.n_cells()) + " on two or more)";
  keep_totals(totals, s);
}

/// The totals of the assembly (the bodies' masses, the norms, the entries of K) kept; a cell
/// folded at a quadrature point of the integration is an input error (check_mesh() tests det J on
/// its own points; this is the solver's quadrature itself).
void Pencil::keep_totals(const AssembledRows& a, Solution& s) {
  s.body_mass = a.body_mass;
  k_norm = a.k_norm, m_norm = a.m_norm, k_entries = a.k_entries;
  if (a.folded > 0)
    throw io::InputError(problem_.mesh.source + ": " + std::to_string(a.folded) + " cells have det J <= 0 at a quadrature point of the FE "
                         "integration, the first is cell " + std::to_string(a.first_folded + 1) + " of physical volume '" +
                         problem_.mesh.groups[static_cast<std::size_t>(problem_.mesh.cell_group[static_cast<std::size_t>(a.first_folded)])].name + "'");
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
