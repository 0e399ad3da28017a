// K and M assembled into compressed rows of the solved coordinates (row_assembly.hpp).
#include "row_assembly.hpp"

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

#include "mode_fields.hpp"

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
  // The solved coordinates of cell c, ascending.
  const auto solved = [&](std::size_t c, std::vector<int>& set) {
    set.assign(maps.index.begin() + maps.start[c * dofs], maps.index.begin() + maps.start[(c + 1) * dofs]);
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
  };

  // The pattern of this block of rows (a pattern of rows it does not own would drop them).
  std::vector<int> pointers(static_cast<std::size_t>(count) + 1, 0), columns;
  {
    IndexSet rows(static_cast<types::global_dof_index>(n));
    rows.add_range(static_cast<types::global_dof_index>(first), static_cast<types::global_dof_index>(last));
    DynamicSparsityPattern dsp(static_cast<types::global_dof_index>(n), static_cast<types::global_dof_index>(n), rows);
    std::vector<int> set;
    std::vector<types::global_dof_index> sorted;  // the index type deal.II instantiates add_entries() for
    for (std::size_t c = 0; c < cells.size(); ++c) {
      solved(c, set);
      sorted.assign(set.begin(), set.end());
      for (const int i : set)
        if (mine(i)) dsp.add_entries(static_cast<types::global_dof_index>(i), sorted.data(), sorted.data() + sorted.size(), true);
    }
    for (const Entries* e : {&extra_k, &extra_m})
      for (std::size_t p = 0; p < e->row.size(); ++p)
        if (mine(e->row[p])) dsp.add(static_cast<types::global_dof_index>(e->row[p]), static_cast<types::global_dof_index>(e->column[p]));
    columns.reserve(dsp.n_nonzero_elements());
    for (int k = 0; k < count; ++k) {
      const auto row = static_cast<types::global_dof_index>(first + k);
      const auto length = dsp.row_length(row);
      for (types::global_dof_index e = 0; e < length; ++e) columns.push_back(static_cast<int>(dsp.column_number(row, e)));
      pointers[static_cast<std::size_t>(k) + 1] = static_cast<int>(columns.size());
    }
  }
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
  struct Copy {
    std::vector<int> set;      // the cell's solved coordinates, ascending
    std::vector<double> k, m;  // its matrices on them, row-major
    double mass = 0.0;         // ∫ρ dV of the cell
    bool folded = false;       // det J ≤ 0 at a quadrature point
    std::size_t position = 0;
    unsigned material = 0;
  };
  const auto worker = [&](const Iterator& it, Scratch& scratch, Copy& copy) {
    const auto& cell = *it;
    const std::size_t c = static_cast<std::size_t>(it - cells.begin());
    const Solid& mat = solids[cell->material_id()];
    const double mu = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio));
    const double lambda = mat.youngs_modulus * mat.poisson_ratio / ((1.0 + mat.poisson_ratio) * (1.0 - 2.0 * mat.poisson_ratio));
    FEValues<3>& values = scratch.values;
    values.reinit(cell);
    FullMatrix<double>& k = scratch.k;
    FullMatrix<double>& m = scratch.m;
    k.reinit(dofs, dofs);
    m.reinit(dofs, dofs);
    copy.mass = 0.0;
    copy.folded = false;
    copy.material = cell->material_id();
    copy.position = c;
    // deal.II step-8: λ div u div v + μ (∇u : ∇v + ∇u : ∇vᵀ), and ρ u · v
    for (unsigned q = 0; q < quadrature.size(); ++q) {
      const double jxw = values.JxW(q);
      copy.mass += mat.density * jxw;
      if (!(jxw > 0.0)) copy.folded = true;
      for (unsigned i = 0; i < dofs; ++i) {
        const Tensor<1, 3> gi = values.shape_grad(i, q);
        const double vi = values.shape_value(i, q);
        for (unsigned j = i; j < dofs; ++j) {
          const Tensor<1, 3> gj = values.shape_grad(j, q);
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
    // onto the solved coordinates: Wᵀ k W with the cell's map W
    solved(c, copy.set);
    const std::size_t size = copy.set.size();
    copy.k.assign(size * size, 0.0);
    copy.m.assign(size * size, 0.0);
    const int* start = maps.start.data() + c * dofs;
    scratch.at.resize(static_cast<std::size_t>(start[dofs] - start[0]));
    bool plain = true;  // each local coordinate one solved coordinate with weight 1 (an untied cell)
    for (int e = start[0]; e < start[dofs]; ++e)
      scratch.at[static_cast<std::size_t>(e - start[0])] =
          static_cast<int>(std::lower_bound(copy.set.begin(), copy.set.end(), maps.index[static_cast<std::size_t>(e)]) - copy.set.begin());
    for (unsigned i = 0; i < dofs && plain; ++i) plain = start[i + 1] - start[i] == 1 && maps.weight[static_cast<std::size_t>(start[i])] == 1.0;
    if (plain) {  // a permutation: k stays exactly symmetric
      for (unsigned i = 0; i < dofs; ++i) {
        const std::size_t row = static_cast<std::size_t>(scratch.at[i]) * size;
        for (unsigned j = 0; j < dofs; ++j) {
          copy.k[row + static_cast<std::size_t>(scratch.at[j])] = k(i, j);
          copy.m[row + static_cast<std::size_t>(scratch.at[j])] = m(i, j);
        }
      }
    } else {
      for (unsigned i = 0; i < dofs; ++i)
        for (int a = start[i]; a < start[i + 1]; ++a) {
          const double wa = maps.weight[static_cast<std::size_t>(a)];
          const std::size_t row = static_cast<std::size_t>(scratch.at[static_cast<std::size_t>(a - start[0])]) * size;
          for (unsigned j = 0; j < dofs; ++j)
            for (int b = start[j]; b < start[j + 1]; ++b) {
              const double w = wa * maps.weight[static_cast<std::size_t>(b)];
              const std::size_t at = row + static_cast<std::size_t>(scratch.at[static_cast<std::size_t>(b - start[0])]);
              copy.k[at] += w * k(i, j);
              copy.m[at] += w * m(i, j);
            }
        }
      // symmetric bit for bit: (p, q) and (q, p) summed their terms in different orders
      for (std::size_t p = 0; p < size; ++p)
        for (std::size_t q = p + 1; q < size; ++q) {
          copy.k[p * size + q] = copy.k[q * size + p] = 0.5 * (copy.k[p * size + q] + copy.k[q * size + p]);
          copy.m[p * size + q] = copy.m[q * size + p] = 0.5 * (copy.m[p * size + q] + copy.m[q * size + p]);
        }
    }
  };
  AssembledRows out;
  out.body_mass.assign(solids.size(), 0.0);
  // In the order of `cells`: entry (i, j) and (j, i) add the same cell values in the same order,
  // on whichever ranks rows i and j are, so K and M come out symmetric bit for bit.
  const auto copier = [&](const Copy& copy) {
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
  WorkStream::run(cells.cbegin(), cells.cend(), worker, copier, Scratch(mapping, fe, quadrature), Copy());
  for (std::size_t p = 0; p < extra_k.row.size(); ++p)
    if (mine(extra_k.row[p])) k_values[entry(extra_k.row[p] - first, extra_k.column[p])] += extra_k.value[p];
  for (std::size_t p = 0; p < extra_m.row.size(); ++p)
    if (mine(extra_m.row[p])) m_values[entry(extra_m.row[p] - first, extra_m.column[p])] += extra_m.value[p];

  // Each matrix without its exact zeros (M couples no two displacement components).
  const auto compress = [&](std::vector<double>& values, CompressedRows& into) {
    into.first = first;
    into.pointers.assign(static_cast<std::size_t>(count) + 1, 0);
    std::size_t kept = 0;
    for (const double v : values) kept += v != 0.0;
    into.columns.reserve(kept);
    into.values.reserve(kept);
    for (int r = 0; r < count; ++r) {
      for (int t = pointers[static_cast<std::size_t>(r)]; t < pointers[static_cast<std::size_t>(r) + 1]; ++t) {
        const double v = values[static_cast<std::size_t>(t)];
        if (v == 0.0) continue;
        into.columns.push_back(columns[static_cast<std::size_t>(t)]);
        into.values.push_back(v);
      }
      into.pointers[static_cast<std::size_t>(r) + 1] = static_cast<int>(into.columns.size());
    }
    std::vector<double>().swap(values);
  };
  compress(m_values, out.m);
  compress(k_values, out.k);
  out.m_norm = largest_row_sum(out.m);
  out.k_norm = largest_row_sum(out.k);
  out.k_entries = static_cast<long long>(out.k.columns.size());
  if (reference && last < n) {  // what the last rank takes from this one
    for (auto [at, sum] : reference_block) {
      const int i = static_cast<int>(at / n), j = static_cast<int>(at % n);
      for (int w = 0; w < 2; ++w)
        if (sum[w] != 0.0) {
          Entries& e = w == 0 ? reference->k : reference->m;
          e.row.push_back(i), e.column.push_back(j), e.value.push_back(sum[w]);
        }
    }
    for (int w = 0; w < 2; ++w) {
      const CompressedRows& rows = w == 0 ? out.k : out.m;
      Entries& e = w == 0 ? reference->k : reference->m;
      for (int r = 0; r < rows.rows(); ++r)
        for (int t = rows.pointers[static_cast<std::size_t>(r)]; t < rows.pointers[static_cast<std::size_t>(r) + 1]; ++t)
          if (rows.columns[static_cast<std::size_t>(t)] >= reference_first)
            e.row.push_back(rows.columns[static_cast<std::size_t>(t)]), e.column.push_back(first + r),
                e.value.push_back(rows.values[static_cast<std::size_t>(t)]);
    }
  }
  return out;
}

namespace {

constexpr int kSizesTag = 31, kIntsTag = 32, kRealsTag = 33;
constexpr int kReferenceSizesTag = 41, kReferenceIntsTag = 42, kReferenceRealsTag = 43;

template <typename T>
void append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

/// Reads a batch's arrays back in the order send_cells() wrote them.
template <typename T>
struct Reader {
  const std::vector<T>& data;
  std::size_t at = 0;
  T next() { return data.at(at++); }
  template <typename U>
  void take(std::vector<U>& into, std::size_t count) {
    if (at + count > data.size()) throw std::logic_error("receive_and_assemble: a short batch");
    into.assign(data.begin() + static_cast<std::ptrdiff_t>(at), data.begin() + static_cast<std::ptrdiff_t>(at + count));
    at += count;
  }
};

}  // namespace

void send_no_cells(int to) {
  long long none[2] = {-1, -1};
  MPI_Send(none, 2, MPI_LONG_LONG, to, kSizesTag, PETSC_COMM_WORLD);
}

void send_cells(const CellBatch& b, int to) {
  const std::size_t cells = b.group.size();
  std::vector<int> ints = {b.order,
                           b.curved ? 1 : 0,
                           static_cast<int>(b.solids.size()),
                           static_cast<int>(cells),
                           static_cast<int>(b.maps.dofs),
                           static_cast<int>(b.maps.index.size()),
                           static_cast<int>(b.extra_k.row.size()),
                           static_cast<int>(b.extra_m.row.size()),
                           b.reference_first};
  append(ints, b.group);
  append(ints, b.cell_index);
  for (const char c : b.counted) ints.push_back(c);
  append(ints, b.maps.start);
  append(ints, b.maps.index);
  for (const Entries* e : {&b.extra_k, &b.extra_m}) append(ints, e->row), append(ints, e->column);
  std::vector<double> reals;
  for (const Solid& s : b.solids) reals.insert(reals.end(), {s.youngs_modulus, s.poisson_ratio, s.density});
  append(reals, b.corners);
  append(reals, b.positions);
  append(reals, b.maps.weight);
  append(reals, b.extra_k.value);
  append(reals, b.extra_m.value);
  long long sizes[2] = {static_cast<long long>(ints.size()), static_cast<long long>(reals.size())};
  if (sizes[0] > INT_MAX || sizes[1] > INT_MAX) {
    send_no_cells(to);
    throw std::runtime_error("the cells of rank " + std::to_string(to) + " are more than 2^31 numbers: use more ranks");
  }
  MPI_Send(sizes, 2, MPI_LONG_LONG, to, kSizesTag, PETSC_COMM_WORLD);
  MPI_Send(ints.data(), static_cast<int>(ints.size()), MPI_INT, to, kIntsTag, PETSC_COMM_WORLD);
  MPI_Send(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, to, kRealsTag, PETSC_COMM_WORLD);
}

namespace {

/// A batch's cells as a triangulation of separate cells in `fields`, in the batch's order; none
/// for an empty batch (rows of extra coordinates alone: deal.II has no empty triangulation).
std::vector<dealii::DoFHandler<3>::active_cell_iterator> separate_cells(const CellBatch& b, ModeFields& fields) {
  using namespace dealii;
  const std::size_t cells = b.group.size();
  std::vector<DoFHandler<3>::active_cell_iterator> list;
  if (cells == 0) return list;
  std::vector<Point<3>> vertices(4 * cells);
  std::vector<CellData<3>> data(cells, CellData<3>(4));
  for (std::size_t c = 0; c < cells; ++c) {
    for (unsigned v = 0; v < 4; ++v) {
      const double* x = b.corners.data() + 12 * c + 3 * v;
      vertices[4 * c + v] = Point<3>(x[0], x[1], x[2]);
      data[c].vertices[v] = static_cast<unsigned>(4 * c + v);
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
    if (c != list.size() || cell->vertex_index(0) != 4 * c || cell->vertex_index(3) != 4 * c + 3)
      throw std::logic_error("assemble_batch: deal.II reordered the cells or their corners");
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

}  // namespace

AssembledRows assemble_batch(const CellBatch& b, int n, int first, int count) {
  ModeFields fields(b.order);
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
    std::vector<int> ints = {static_cast<int>(reference.k.row.size()), static_cast<int>(reference.m.row.size())};
    std::vector<double> reals;
    for (const Entries* e : {&reference.k, &reference.m}) append(ints, e->row), append(ints, e->column), append(reals, e->value);
    long long sizes[2] = {static_cast<long long>(ints.size()), static_cast<long long>(reals.size())};
    if (sizes[0] > INT_MAX) throw std::logic_error("merge_reference_rows: more than 2^31 entries of the reference rows");
    MPI_Send(sizes, 2, MPI_LONG_LONG, last, kReferenceSizesTag, PETSC_COMM_WORLD);
    MPI_Send(ints.data(), static_cast<int>(ints.size()), MPI_INT, last, kReferenceIntsTag, PETSC_COMM_WORLD);
    MPI_Send(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, last, kReferenceRealsTag, PETSC_COMM_WORLD);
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
    long long sizes[2] = {0, 0};
    MPI_Recv(sizes, 2, MPI_LONG_LONG, from, kReferenceSizesTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<int> ints(static_cast<std::size_t>(sizes[0]));
    std::vector<double> reals(static_cast<std::size_t>(sizes[1]));
    MPI_Recv(ints.data(), static_cast<int>(ints.size()), MPI_INT, from, kReferenceIntsTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
    MPI_Recv(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, from, kReferenceRealsTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
    std::size_t i = 2, v = 0;
    for (int w = 0; w < 2; ++w) {
      auto& into = w == 0 ? k_rows : m_rows;
      const auto count = static_cast<std::size_t>(ints[static_cast<std::size_t>(w)]);
      for (std::size_t e = 0; e < count; ++e) {
        const int row = ints[i + e], column = ints[i + count + e];
        if (row < first + tail || row >= first + rows) throw std::logic_error("merge_reference_rows: an entry outside the reference rows");
        into[static_cast<std::size_t>(row - first - tail)][column] += reals[v + e];
      }
      i += 2 * count, v += count;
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

AssembledRows receive_and_assemble(int n, int first, int count) {
  long long sizes[2] = {0, 0};
  MPI_Recv(sizes, 2, MPI_LONG_LONG, 0, kSizesTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  if (sizes[0] < 0) throw std::runtime_error("rank 0 sent no cells");  // and reports why
  std::vector<int> ints(static_cast<std::size_t>(sizes[0]));
  std::vector<double> reals(static_cast<std::size_t>(sizes[1]));
  MPI_Recv(ints.data(), static_cast<int>(ints.size()), MPI_INT, 0, kIntsTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  MPI_Recv(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, 0, kRealsTag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  AssembledRows out;
  {
    CellBatch b;
    Reader<int> in{ints};
    Reader<double> re{reals};
    b.order = in.next();
    b.curved = in.next() != 0;
    const auto solids = static_cast<std::size_t>(in.next()), cells = static_cast<std::size_t>(in.next());
    b.maps.dofs = static_cast<unsigned>(in.next());
    const auto entries = static_cast<std::size_t>(in.next()), extra_k = static_cast<std::size_t>(in.next()),
               extra_m = static_cast<std::size_t>(in.next());
    b.reference_first = in.next();
    in.take(b.group, cells);
    in.take(b.cell_index, cells);
    in.take(b.counted, cells);
    in.take(b.maps.start, cells * b.maps.dofs + 1);
    in.take(b.maps.index, entries);
    in.take(b.extra_k.row, extra_k);
    in.take(b.extra_k.column, extra_k);
    in.take(b.extra_m.row, extra_m);
    in.take(b.extra_m.column, extra_m);
    std::vector<int>().swap(ints);
    for (std::size_t s = 0; s < solids; ++s) {
      Solid solid;
      solid.youngs_modulus = re.next(), solid.poisson_ratio = re.next(), solid.density = re.next();
      b.solids.push_back(solid);
    }
    re.take(b.corners, 12 * cells);
    re.take(b.positions, b.curved ? cells * b.maps.dofs : 0);
    re.take(b.maps.weight, entries);
    re.take(b.extra_k.value, extra_k);
    re.take(b.extra_m.value, extra_m);
    std::vector<double>().swap(reals);
    out = assemble_batch(b, n, first, count);
  }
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
