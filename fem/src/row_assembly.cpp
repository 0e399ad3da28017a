// K and M assembled into compressed rows of the solved coordinates (row_assembly.hpp).
#include "row_assembly.hpp"
#include "rank_dofs.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <petscsys.h>

#include <deal.II/base/index_set.h>
#include <deal.II/base/work_stream.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>

#include "discretisation.hpp"
#include "mpi_messages.hpp"

namespace gearvib::fem {

namespace {

/// The largest sum of |entries| over the rows (the 1-norm of a symmetric matrix).
double largest_row_sum(const CompressedRows& c) {
  double norm = 0.0;
  for (int r = 0; r < c.rows(); ++r) {
    double sum = 0.0;
    for (int t = c.pointers[static_cast<std::size_t>(r)]; t < c.pointers[static_cast<std::size_t>(r) + 1]; ++t)
      sum += std::abs(c.values[static_cast<std::size_t>(t)]);
    norm = std::max(norm, sum);
  }
  return norm;
}

}  // namespace

namespace {

/// The solved coordinates of cell c of `maps`, ascending.
void solved_coordinates(const CellMaps& maps, std::size_t c, std::vector<int>& set) {
  const unsigned dofs = maps.dofs;
  set.assign(maps.index.begin() + maps.start[c * dofs], maps.index.begin() + maps.start[(c + 1) * dofs]);
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
}

/// The pattern of rows [first, first + count) of n: every pair of solved coordinates that share a
/// cell, and the extra entries (a pattern of rows it does not own would drop them).
CompressedRows row_pattern(const CellMaps& maps, std::size_t n_cells, int n, int first, int count, const Entries& extra_k,
                           const Entries& extra_m) {
  using dealii::types::global_dof_index;
  const int last = first + count;
  const auto mine = [&](int i) { return i >= first && i < last; };
  CompressedRows pattern;
  pattern.first = first;
  pattern.pointers.assign(static_cast<std::size_t>(count) + 1, 0);
  dealii::IndexSet rows(static_cast<global_dof_index>(n));
  rows.add_range(static_cast<global_dof_index>(first), static_cast<global_dof_index>(last));
  dealii::DynamicSparsityPattern dsp(static_cast<global_dof_index>(n), static_cast<global_dof_index>(n), rows);
  std::vector<int> set;
  std::vector<global_dof_index> sorted;  // the index type deal.II instantiates add_entries() for
  for (std::size_t c = 0; c < n_cells; ++c) {
    solved_coordinates(maps, c, set);
    sorted.assign(set.begin(), set.end());
    for (const int i : set)
      if (mine(i)) dsp.add_entries(static_cast<global_dof_index>(i), sorted.data(), sorted.data() + sorted.size(), true);
  }
  for (const Entries* e : {&extra_k, &extra_m})
    for (std::size_t p = 0; p < e->row.size(); ++p)
      if (mine(e->row[p])) dsp.add(static_cast<global_dof_index>(e->row[p]), static_cast<global_dof_index>(e->column[p]));
  pattern.columns.reserve(dsp.n_nonzero_elements());
  for (int k = 0; k < count; ++k) {
    const auto row = static_cast<global_dof_index>(first + k);
    const auto length = dsp.row_length(row);
    for (global_dof_index e = 0; e < length; ++e) pattern.columns.push_back(static_cast<int>(dsp.column_number(row, e)));
    pattern.pointers[static_cast<std::size_t>(k) + 1] = static_cast<int>(pattern.columns.size());
  }
  return pattern;
}

/// One cell's matrices on its solved coordinates, for the copier of assemble_rows().
struct CellMatrices {
  std::vector<int> set;      // the cell's solved coordinates, ascending
  std::vector<double> k, m;  // its matrices on them, row-major
  double mass = 0.0;         // ∫ρ dV of the cell
  bool folded = false;       // det J ≤ 0 at a quadrature point
  std::size_t position = 0;
  unsigned material = 0;
};

/// deal.II step-8's elasticity, λ div u div v + μ (∇u : ∇v + ∇u : ∇vᵀ), and the consistent mass
/// ρ u · v of the cell `values` is set on, both triangles; its mass and whether it folds.
void cell_stiffness_and_mass(const dealii::FEValues<3>& values, const std::vector<unsigned>& component, const Solid& mat,
                             dealii::FullMatrix<double>& k, dealii::FullMatrix<double>& m, CellMatrices& copy) {
  const unsigned dofs = values.get_fe().n_dofs_per_cell();
  const double mu = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio));
  const double lambda = mat.youngs_modulus * mat.poisson_ratio / ((1.0 + mat.poisson_ratio) * (1.0 - 2.0 * mat.poisson_ratio));
  k.reinit(dofs, dofs);
  m.reinit(dofs, dofs);
  copy.mass = 0.0;
  copy.folded = false;
  for (unsigned q = 0; q < values.get_quadrature().size(); ++q) {
    const double jxw = values.JxW(q);
    copy.mass += mat.density * jxw;
    if (!(jxw > 0.0)) copy.folded = true;
    for (unsigned i = 0; i < dofs; ++i) {
      const dealii::Tensor<1, 3> gi = values.shape_grad(i, q);
      const double vi = values.shape_value(i, q);
      for (unsigned j = i; j < dofs; ++j) {
        const dealii::Tensor<1, 3> gj = values.shape_grad(j, q);
        double kij = gi[component[i]] * gj[component[j]] * lambda + gi[component[j]] * gj[component[i]] * mu;
        if (component[i] == component[j]) {
          kij += (gi * gj) * mu;
          m(i, j) += mat.density * vi * values.shape_value(j, q) * jxw;
        }
        k(i, j) += kij * jxw;
      }
    }
  }
  for (unsigned i = 0; i < dofs; ++i)
    for (unsigned j = 0; j < i; ++j) k(i, j) = k(j, i), m(i, j) = m(j, i);
}

/// The cell matrices k, m of cell c onto its solved coordinates, Wᵀ k W with the cell's map W,
/// exactly symmetric. `at` is scratch.
void onto_solved(const CellMaps& maps, std::size_t c, const dealii::FullMatrix<double>& k, const dealii::FullMatrix<double>& m,
                 std::vector<int>& at, CellMatrices& copy) {
  const unsigned dofs = maps.dofs;
  solved_coordinates(maps, c, copy.set);
  const std::size_t size = copy.set.size();
  copy.k.assign(size * size, 0.0);
  copy.m.assign(size * size, 0.0);
  const int* start = maps.start.data() + c * dofs;
  at.resize(static_cast<std::size_t>(start[dofs] - start[0]));
  bool plain = true;  // each local coordinate one solved coordinate with weight 1 (an untied cell)
  for (int e = start[0]; e < start[dofs]; ++e)
    at[static_cast<std::size_t>(e - start[0])] =
        static_cast<int>(std::lower_bound(copy.set.begin(), copy.set.end(), maps.index[static_cast<std::size_t>(e)]) - copy.set.begin());
  for (unsigned i = 0; i < dofs && plain; ++i) plain = start[i + 1] - start[i] == 1 && maps.weight[static_cast<std::size_t>(start[i])] == 1.0;
  if (plain) {  // a permutation: k stays exactly symmetric
    for (unsigned i = 0; i < dofs; ++i) {
      const std::size_t row = static_cast<std::size_t>(at[i]) * size;
      for (unsigned j = 0; j < dofs; ++j) {
        copy.k[row + static_cast<std::size_t>(at[j])] = k(i, j);
        copy.m[row + static_cast<std::size_t>(at[j])] = m(i, j);
      }
    }
    return;
  }
  for (unsigned i = 0; i < dofs; ++i)
    for (int a = start[i]; a < start[i + 1]; ++a) {
      const double wa = maps.weight[static_cast<std::size_t>(a)];
      const std::size_t row = static_cast<std::size_t>(at[static_cast<std::size_t>(a - start[0])]) * size;
      for (unsigned j = 0; j < dofs; ++j)
        for (int b = start[j]; b < start[j + 1]; ++b) {
          const double w = wa * maps.weight[static_cast<std::size_t>(b)];
          const std::size_t place = row + static_cast<std::size_t>(at[static_cast<std::size_t>(b - start[0])]);
          copy.k[place] += w * k(i, j);
          copy.m[place] += w * m(i, j);
        }
    }
  // symmetric bit for bit: (p, q) and (q, p) summed their terms in different orders
  for (std::size_t p = 0; p < size; ++p)
    for (std::size_t q = p + 1; q < size; ++q) {
      copy.k[p * size + q] = copy.k[q * size + p] = 0.5 * (copy.k[p * size + q] + copy.k[q * size + p]);
      copy.m[p * size + q] = copy.m[q * size + p] = 0.5 * (copy.m[p * size + q] + copy.m[q * size + p]);
    }
}

/// `values` on `pattern` without their exact zeros (M couples no two displacement components);
/// `values` is freed.
CompressedRows compress(const CompressedRows& pattern, std::vector<double>& values) {
  CompressedRows into;
  into.first = pattern.first;
  into.pointers.assign(pattern.pointers.size(), 0);
  std::size_t kept = 0;
  for (const double v : values) kept += v != 0.0;
  into.columns.reserve(kept);
  into.values.reserve(kept);
  for (int r = 0; r < pattern.rows(); ++r) {
    for (int t = pattern.pointers[static_cast<std::size_t>(r)]; t < pattern.pointers[static_cast<std::size_t>(r) + 1]; ++t) {
      const double v = values[static_cast<std::size_t>(t)];
      if (v == 0.0) continue;
      into.columns.push_back(pattern.columns[static_cast<std::size_t>(t)]);
      into.values.push_back(v);
    }
    into.pointers[static_cast<std::size_t>(r) + 1] = static_cast<int>(into.columns.size());
  }
  std::vector<double>().swap(values);
  return into;
}

/// What the last rank takes from a rank without the reference rows (assemble_rows()): its
/// counted cells' block among the reference coordinates, and its rows' entries in the reference
/// columns, transposed.
void reference_entries(const std::unordered_map<long long, std::array<double, 2>>& block, const AssembledRows& out, int n,
                       int reference_first, ReferenceEntries& reference) {
  for (auto [at, sum] : block) {
    const int i = static_cast<int>(at / n), j = static_cast<int>(at % n);
    for (int w = 0; w < 2; ++w)
      if (sum[w] != 0.0) {
        Entries& e = w == 0 ? reference.k : reference.m;
        e.row.push_back(i), e.column.push_back(j), e.value.push_back(sum[w]);
      }
  }
  for (int w = 0; w < 2; ++w) {
    const CompressedRows& rows = w == 0 ? out.k : out.m;
    Entries& e = w == 0 ? reference.k : reference.m;
    for (int r = 0; r < rows.rows(); ++r)
      for (int t = rows.pointers[static_cast<std::size_t>(r)]; t < rows.pointers[static_cast<std::size_t>(r) + 1]; ++t)
        if (rows.columns[static_cast<std::size_t>(t)] >= reference_first)
          e.row.push_back(rows.columns[static_cast<std::size_t>(t)]), e.column.push_back(rows.first + r),
              e.value.push_back(rows.values[static_cast<std::size_t>(t)]);
  }
}

}  // namespace

AssembledRows assemble_rows(const std::vector<dealii::DoFHandler<3>::active_cell_iterator>& cells, const std::vector<char>& counted,
                            const std::vector<int>& cell_index, const CellMaps& maps, const dealii::Mapping<3>& mapping,
                            const dealii::FESystem<3>& fe, const dealii::Quadrature<3>& quadrature, const std::vector<Solid>& solids,
                            int n, int first, int count, int reference_first, const Entries& extra_k, const Entries& extra_m,
                            ReferenceEntries* reference) {
  using namespace dealii;
  const unsigned dofs = fe.n_dofs_per_cell();
  if (maps.dofs != dofs || maps.cells() != cells.size() || counted.size() != cells.size() || cell_index.size() != cells.size())
    throw std::logic_error("assemble_rows: the cell maps do not match the cells");
  const int last = first + count;
  const auto mine = [&](int i) { return i >= first && i < last; };
  // the last rank's block among the reference coordinates, from this rank's counted cells
  // (added in the order of `cells`), for merge_reference_rows()
  std::unordered_map<long long, std::array<double, 2>> reference_block;
  const CompressedRows pattern = row_pattern(maps, cells.size(), n, first, count, extra_k, extra_m);
  const std::vector<int>& pointers = pattern.pointers;
  const std::vector<int>& columns = pattern.columns;
  std::vector<double> k_values(columns.size(), 0.0), m_values(columns.size(), 0.0);
  // the entry of column j in local row r (present by construction)
  const auto entry = [&](int r, int j) {
    const auto begin = columns.begin() + pointers[static_cast<std::size_t>(r)], end = columns.begin() + pointers[static_cast<std::size_t>(r) + 1];
    return static_cast<std::size_t>(std::lower_bound(begin, end, j) - columns.begin());
  };

  std::vector<unsigned> component(dofs);
  for (unsigned k = 0; k < dofs; ++k) component[k] = fe.system_to_component_index(k).first;
  using Iterator = std::vector<DoFHandler<3>::active_cell_iterator>::const_iterator;
  struct Scratch {
    Scratch(const Mapping<3>& mapping, const FiniteElement<3>& fe, const Quadrature<3>& q)
        : values(mapping, fe, q, update_values | update_gradients | update_JxW_values) {}
    Scratch(const Scratch& other)
        : values(other.values.get_mapping(), other.values.get_fe(), other.values.get_quadrature(), other.values.get_update_flags()) {}
    FEValues<3> values;
    FullMatrix<double> k, m;
    std::vector<int> at;  // the place in `set` of each map entry of the cell
  };
  const auto worker = [&](const Iterator& it, Scratch& scratch, CellMatrices& copy) {
    const auto& cell = *it;
    const std::size_t c = static_cast<std::size_t>(it - cells.begin());
    scratch.values.reinit(cell);
    copy.material = cell->material_id();
    copy.position = c;
    cell_stiffness_and_mass(scratch.values, component, solids[cell->material_id()], scratch.k, scratch.m, copy);
    onto_solved(maps, c, scratch.k, scratch.m, scratch.at, copy);
  };
  AssembledRows out;
  out.body_mass.assign(solids.size(), 0.0);
  // In the order of `cells`: entry (i, j) and (j, i) add the same cell values in the same order,
  // on whichever ranks rows i and j are, so K and M come out symmetric bit for bit.
  const auto copier = [&](const CellMatrices& copy) {
    if (counted[copy.position]) {
      out.body_mass[copy.material] += copy.mass;
      if (copy.folded) {
        ++out.folded;
        const long long index = cell_index[copy.position];
        if (out.first_folded < 0 || index < out.first_folded) out.first_folded = index;
      }
    }
    const std::size_t size = copy.set.size();
    const bool counted_here = counted[copy.position] != 0;
    for (std::size_t a = 0; a < size; ++a) {
      const int i = copy.set[a];
      const bool reference_row = i >= reference_first;
      if (!mine(i)) {
        if (reference_row && reference && counted_here)
          for (std::size_t b = 0; b < size; ++b)
            if (copy.set[b] >= reference_first) {
              auto& sum = reference_block[static_cast<long long>(i) * n + copy.set[b]];
              sum[0] += copy.k[a * size + b], sum[1] += copy.m[a * size + b];
            }
        continue;
      }
      const int r = i - first;
      std::size_t t = static_cast<std::size_t>(pointers[static_cast<std::size_t>(r)]);
      for (std::size_t b = 0; b < size; ++b) {
        while (columns[t] != copy.set[b]) ++t;  // the row holds every column of the cell, ascending
        const int j = copy.set[b];
        if (reference_row && (j >= reference_first ? !counted_here : !mine(j))) continue;  // assemble_rows()'s three parts
        k_values[t] += copy.k[a * size + b];
        m_values[t] += copy.m[a * size + b];
      }
    }
  };
  WorkStream::run(cells.cbegin(), cells.cend(), worker, copier, Scratch(mapping, fe, quadrature), CellMatrices());
  for (std::size_t p = 0; p < extra_k.row.size(); ++p)
    if (mine(extra_k.row[p])) k_values[entry(extra_k.row[p] - first, extra_k.column[p])] += extra_k.value[p];
  for (std::size_t p = 0; p < extra_m.row.size(); ++p)
    if (mine(extra_m.row[p])) m_values[entry(extra_m.row[p] - first, extra_m.column[p])] += extra_m.value[p];
  out.m = compress(pattern, m_values);
  out.k = compress(pattern, k_values);
  out.m_norm = largest_row_sum(out.m);
  out.k_norm = largest_row_sum(out.k);
  out.k_entries = static_cast<long long>(out.k.columns.size());
  if (reference && last < n) reference_entries(reference_block, out, n, reference_first, *reference);
  return out;
}

namespace {

/// The fields of a batch of cells, in the one order in which they are sent and received.
template <typename Archive, typename Batch>
void batch_fields(Archive& a, Batch& b) {
  a.value(b.order);
  a.value(b.curved);
  a.value(b.reference_first);
  a.value(b.maps.dofs);
  a.array(b.solid_values);
  a.array(b.group);
  a.array(b.cell_index);
  a.array(b.counted);
  a.array(b.corners);
  a.array(b.vertices);
  a.array(b.positions);
  a.array(b.maps.start);
  a.array(b.maps.index);
  a.array(b.maps.weight);
  for (auto* e : {&b.extra_k, &b.extra_m}) a.array(e->row), a.array(e->column), a.array(e->value);
}

/// The fields of the entries a rank sends the last rank for its reference rows.
template <typename Archive, typename Reference>
void reference_fields(Archive& a, Reference& r) {
  for (auto* e : {&r.k, &r.m}) a.array(e->row), a.array(e->column), a.array(e->value);
}

}  // namespace

void send_cells(const CellBatch& b, int to) {
  struct View {  // the batch as batch_fields() reads it
    const int order;
    const bool curved;
    const int reference_first;
    const CellMaps& maps;
    std::vector<double> solid_values;
    const std::vector<int>& group;
    const std::vector<int>& cell_index;
    const std::vector<char>& counted;
    const std::vector<double>& corners;
    const std::vector<int>& vertices;
    const std::vector<double>& positions;
    const Entries& extra_k;
    const Entries& extra_m;
  } view{b.order, b.curved, b.reference_first, b.maps, {}, b.group, b.cell_index, b.counted, b.corners, b.vertices, b.positions, b.extra_k, b.extra_m};
  for (const Solid& s : b.solids) view.solid_values.insert(view.solid_values.end(), {s.youngs_modulus, s.poisson_ratio, s.density});
  Pack message;
  batch_fields(message, view);
  send_message(message, to, kCellsTag, "the cells of rank " + std::to_string(to));
}

std::vector<dealii::DoFHandler<3>::active_cell_iterator> separate_cells(const CellBatch& b, Discretisation& fields, bool shared_corners) {
  using namespace dealii;
  const std::size_t cells = b.group.size();
  std::vector<DoFHandler<3>::active_cell_iterator> list;
  if (cells == 0) return list;
  std::vector<Point<3>> vertices;
  vertices.reserve(4 * cells);
  std::unordered_map<int, unsigned> vertex_at;  // shared_corners: each vertex of the mesh once
  std::vector<CellData<3>> data(cells, CellData<3>(4));
  for (std::size_t c = 0; c < cells; ++c) {
    for (unsigned v = 0; v < 4; ++v) {
      const double* x = b.corners.data() + 12 * c + 3 * v;
      auto vertex = static_cast<unsigned>(vertices.size());
      if (shared_corners) vertex = vertex_at.emplace(b.vertices.at(4 * c + v), vertex).first->second;
      if (vertex == vertices.size()) vertices.emplace_back(x[0], x[1], x[2]);
      data[c].vertices[v] = vertex;
    }
    data[c].material_id = static_cast<types::material_id>(b.group[c]);
  }
  fields.triangulation.create_triangulation(vertices, data, SubCellData());
  fields.dof_handler.reinit(fields.triangulation);
  fields.dof_handler.distribute_dofs(fields.fe);
  const unsigned dofs = fields.fe.n_dofs_per_cell();
  list.reserve(cells);
  for (const auto& cell : fields.dof_handler.active_cell_iterators()) {
    const auto c = static_cast<std::size_t>(cell->active_cell_index());
    bool same = c == list.size();
    for (unsigned v = 0; v < 4 && same; ++v) same = cell->vertex_index(v) == data[c].vertices[v];
    if (!same) throw std::logic_error("separate_cells: deal.II reordered the cells or their corners");
    list.push_back(cell);
  }
  if (b.curved) {
    fields.positions.reinit(fields.dof_handler.n_dofs());
    std::vector<types::global_dof_index> local(dofs);
    for (std::size_t c = 0; c < cells; ++c) {
      list[c]->get_dof_indices(local);
      for (unsigned i = 0; i < dofs; ++i) fields.positions[local[i]] = b.positions[c * dofs + i];
    }
    fields.curved = std::make_unique<MappingFEField<3, 3, Vector<double>>>(fields.dof_handler, fields.positions);
  }
  return list;
}

AssembledRows assemble_batch(const CellBatch& b, int n, int first, int count) {
  Discretisation fields(b.order);
  const auto list = separate_cells(b, fields);
  ReferenceEntries reference;
  AssembledRows out = assemble_rows(list, b.counted, b.cell_index, b.maps, fields.mapping(), fields.fe, fields.quadrature(), b.solids, n,
                                    first, count, b.reference_first, b.extra_k, b.extra_m, &reference);
  merge_reference_rows(out, reference, b.reference_first);
  return out;
}

void merge_reference_rows(AssembledRows& mine, const ReferenceEntries& reference, int reference_first) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  const int last = ranks - 1;
  if (rank != last) {
    Pack message;
    reference_fields(message, reference);
    send_message(message, last, kReferenceEntriesTag, "the entries of the reference rows of rank " + std::to_string(rank));
    return;
  }
  // this rank's reference rows as maps of column to value, then each other rank's entries added
  const int first = mine.k.first, rows = mine.k.rows(), tail = std::max(reference_first - first, 0);
  std::vector<std::map<int, double>> k_rows(static_cast<std::size_t>(rows - tail)), m_rows(k_rows.size());
  const auto open = [&](const CompressedRows& c, std::vector<std::map<int, double>>& into) {
    for (int r = tail; r < rows; ++r)
      for (int t = c.pointers[static_cast<std::size_t>(r)]; t < c.pointers[static_cast<std::size_t>(r) + 1]; ++t)
        into[static_cast<std::size_t>(r - tail)][c.columns[static_cast<std::size_t>(t)]] = c.values[static_cast<std::size_t>(t)];
  };
  open(mine.k, k_rows);
  open(mine.m, m_rows);
  for (int from = 0; from < last; ++from) {
    Unpack message = receive_message(from, kReferenceEntriesTag);
    ReferenceEntries theirs;
    reference_fields(message, theirs);
    for (int w = 0; w < 2; ++w) {
      auto& into = w == 0 ? k_rows : m_rows;
      const Entries& e = w == 0 ? theirs.k : theirs.m;
      if (e.column.size() != e.row.size() || e.value.size() != e.row.size())
        throw std::logic_error("merge_reference_rows: entries of unequal lengths");
      for (std::size_t p = 0; p < e.row.size(); ++p) {
        const int row = e.row[p];
        if (row < first + tail || row >= first + rows) throw std::logic_error("merge_reference_rows: an entry outside the reference rows");
        into[static_cast<std::size_t>(row - first - tail)][e.column[p]] += e.value[p];
      }
    }
  }
  // the rows rebuilt from `tail` on, without exact zeros; the norms and entries over all rows
  const auto close = [&](CompressedRows& c, const std::vector<std::map<int, double>>& from) {
    const auto kept = static_cast<std::size_t>(c.pointers[static_cast<std::size_t>(tail)]);
    c.columns.resize(kept), c.values.resize(kept), c.pointers.resize(static_cast<std::size_t>(tail) + 1);
    for (const auto& row : from) {
      for (const auto& [column, value] : row)
        if (value != 0.0) c.columns.push_back(column), c.values.push_back(value);
      c.pointers.push_back(static_cast<int>(c.columns.size()));
    }
  };
  close(mine.k, k_rows);
  close(mine.m, m_rows);
  mine.k_norm = largest_row_sum(mine.k);
  mine.m_norm = largest_row_sum(mine.m);
  mine.k_entries = static_cast<long long>(mine.k.columns.size());
}

CellBatch receive_cells(int from) {
  Unpack message = receive_message(from, kCellsTag);  // the sender sent none: it reports why
  CellBatch b;
  struct View {
    int& order;
    bool& curved;
    int& reference_first;
    CellMaps& maps;
    std::vector<double> solid_values;
    std::vector<int>& group;
    std::vector<int>& cell_index;
    std::vector<char>& counted;
    std::vector<double>& corners;
    std::vector<int>& vertices;
    std::vector<double>& positions;
    Entries& extra_k;
    Entries& extra_m;
  } view{b.order, b.curved, b.reference_first, b.maps, {}, b.group, b.cell_index, b.counted, b.corners, b.vertices, b.positions, b.extra_k, b.extra_m};
  batch_fields(message, view);
  if (!message.done() || view.solid_values.size() % 3 != 0) throw std::logic_error("receive_cells: a batch of the wrong length");
  for (std::size_t s = 0; s < view.solid_values.size(); s += 3)
    b.solids.push_back({view.solid_values[s], view.solid_values[s + 1], view.solid_values[s + 2]});
  return b;
}

AssembledRows receive_and_assemble(int n, int first, int count) {
  AssembledRows out = assemble_batch(rank_dofs()->batch(true), n, first, count);
  reduce_totals(out);
  return out;
}

void reduce_totals(AssembledRows& a) {
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const bool root = rank == 0;
  const auto in_place = [&](void* mine) { return root ? MPI_IN_PLACE : mine; };
  MPI_Reduce(in_place(a.body_mass.data()), a.body_mass.data(), static_cast<int>(a.body_mass.size()), MPI_DOUBLE, MPI_SUM, 0,
             PETSC_COMM_WORLD);
  long long counts[2] = {a.folded, a.k_entries};
  MPI_Reduce(in_place(counts), counts, 2, MPI_LONG_LONG, MPI_SUM, 0, PETSC_COMM_WORLD);
  long long first_folded = a.first_folded < 0 ? LLONG_MAX : a.first_folded;
  MPI_Reduce(in_place(&first_folded), &first_folded, 1, MPI_LONG_LONG, MPI_MIN, 0, PETSC_COMM_WORLD);
  double norms[2] = {a.k_norm, a.m_norm};
  MPI_Reduce(in_place(norms), norms, 2, MPI_DOUBLE, MPI_MAX, 0, PETSC_COMM_WORLD);
  if (!root) return;
  a.folded = counts[0], a.k_entries = counts[1];
  a.first_folded = first_folded == LLONG_MAX ? -1 : first_folded;
  a.k_norm = norms[0], a.m_norm = norms[1];
}

}  // namespace gearvib::fem
