// The solved coordinates under mpirun: each rank's part of the mesh, its DoFs, ties and
// numbering (rank_dofs.hpp).
#include "rank_dofs.hpp"

#include <algorithm>
#include <climits>
#include <map>
#include <numeric>

#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi.templates.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/grid/tria_description.h>

#include "gearvib/core/error.hpp"
#include "gearvib/fem/mesh_data.hpp"
#include "gearvib/fem/mpi.hpp"
#include "assembled_rows.hpp"
#include "mpi_messages.hpp"
#include "mpi_runtime.hpp"

namespace gearvib::fem {

using dealii::Point;
using Index = dealii::types::global_dof_index;
using Description = dealii::TriangulationDescription::Description<3, 3>;

namespace {

constexpr int kFree = -1, kClamped = -2;  // a coordinate's state, else the tied node's index

/// The fields of a rank's problem and the bytes of its triangulation's description, in the one
/// order in which they are sent and received.
template <typename Archive, typename P>
void problem_fields(Archive& a, P& p, std::vector<char>& description) {
  constexpr bool reading = !std::is_const_v<P>;
  a.value(p.order), a.value(p.curved), a.value(p.clamps), a.value(p.deflate), a.value(p.n_extra);
  int nodes = static_cast<int>(p.nodes.size());
  a.value(nodes);
  if constexpr (reading) p.nodes.resize(static_cast<std::size_t>(nodes));
  for (auto& node : p.nodes) {
    int tie = static_cast<int>(node.tie);
    a.value(tie);
    if constexpr (reading) node.tie = static_cast<Tie>(tie);
    a.value(node.group), a.value(node.offset), a.value(node.hub_radius), a.value(node.patch_half_angle);
    for (int d = 0; d < 3; ++d) a.value(node.centre(d)), a.value(node.patch_point(d));
  }
  std::vector<double> solids;
  if constexpr (!reading)
    for (const Solid& s : p.solids) solids.insert(solids.end(), {s.youngs_modulus, s.poisson_ratio, s.density});
  a.array(solids);
  if constexpr (reading)
    for (std::size_t s = 0; s + 2 < solids.size(); s += 3) p.solids.push_back({solids[s], solids[s + 1], solids[s + 2]});
  for (auto* e : {&p.extra_k, &p.extra_m}) a.array(e->row), a.array(e->column), a.array(e->value);
  a.array(p.cell), a.array(p.vertices), a.array(p.mid_edge), a.array(p.clamped), a.array(p.piece);
  a.array(description);
}

/// The mesh's whole triangulation (no DoFs), its cells in the mesh's order.
void whole_triangulation(const MeshData& mesh, dealii::Triangulation<3>& into) {
  using namespace dealii;
  std::vector<Point<3>> vertices;
  vertices.reserve(mesh.nodes.size());
  for (const auto& x : mesh.nodes) vertices.emplace_back(x.x(), x.y(), x.z());
  std::vector<CellData<3>> cells(mesh.cells.size(), CellData<3>(4));
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    for (int k = 0; k < 4; ++k) cells[c].vertices[k] = static_cast<unsigned>(mesh.cells[c][k]);
    cells[c].material_id = static_cast<types::material_id>(mesh.cell_group[c]);
  }
  into.create_triangulation(vertices, cells, SubCellData());
}

/// The node of each support point of a cell: its 4 corners, then (P2) its 6 edges in kCellEdges
/// order, the curved mesh's mid-edge node or the edge's midpoint.
Eigen::Vector3d cell_node(const MeshData& mesh, int c, int k, bool curved) {
  const auto& corners = mesh.cells[static_cast<std::size_t>(c)];
  if (k < 4) return mesh.nodes[static_cast<std::size_t>(corners[static_cast<std::size_t>(k)])];
  const int e = k - 4;
  if (curved) return mesh.mid_edge[static_cast<std::size_t>(c)][static_cast<std::size_t>(e)];
  return 0.5 * (mesh.nodes[static_cast<std::size_t>(corners[kCellEdges[e][0]])] + mesh.nodes[static_cast<std::size_t>(corners[kCellEdges[e][1]])]);
}

/// Rank r's problem: its cells (those of its description) with their facts.
RankProblem part_of(const Problem& problem, bool curved, const Description& d, const std::vector<int>& pieces, const Entries& extra_k,
                    const Entries& extra_m, int r) {
  RankProblem p;
  p.order = problem.order;
  p.curved = curved;
  p.clamps = static_cast<bool>(problem.clamped);
  p.deflate = !pieces.empty();
  for (const ReferenceNode* node : tied_nodes(problem)) {
    p.nodes.push_back(*node);
    p.nodes.back().name.clear(), p.nodes.back().key.clear();
  }
  p.n_extra = static_cast<int>(problem.extra.size());
  p.solids = solids_of(problem);
  if (r == mpi_ranks() - 1) p.extra_k = extra_k, p.extra_m = extra_m;
  for (const auto id : d.coarse_cell_index_to_coarse_cell_id) p.cell.push_back(static_cast<int>(id));
  std::sort(p.cell.begin(), p.cell.end());
  const int points = problem.order == 2 ? 10 : 4;
  for (const int c : p.cell) {
    for (int v = 0; v < 4; ++v) p.vertices.push_back(problem.mesh.cells[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)]);
    if (curved)
      for (int e = 0; e < 6; ++e)
        for (int k = 0; k < 3; ++k) p.mid_edge.push_back(problem.mesh.mid_edge[static_cast<std::size_t>(c)][static_cast<std::size_t>(e)](k));
    if (p.clamps)
      for (int k = 0; k < points; ++k) p.clamped.push_back(problem.clamped(cell_node(problem.mesh, c, k, curved)) ? 1 : 0);
    if (p.deflate) p.piece.push_back(pieces[static_cast<std::size_t>(c)]);
  }
  return p;
}

/// Whether every rank has its part: rank 0 says, after sending them all or failing to (a part
/// beyond MPI's counts), so that no rank starts the collective construction alone.
bool all_have_parts(bool sent) {
  int ok = sent ? 1 : 0;
  MPI_Bcast(&ok, 1, MPI_INT, 0, solve_communicator());
  return ok == 1;
}

}  // namespace

/// What this rank knows of each coordinate of its cells (owned or ghost), by its place in
/// `relevant`.
struct RankDofs::Seen {
  dealii::IndexSet owned, relevant;
  std::vector<Index> owned_first;  ///< the first FE coordinate of each rank, then n_fe
  std::vector<Point<3>> support;
  std::vector<unsigned char> component;
  std::vector<int> state;  ///< kFree, kClamped or the tied node
  std::vector<int> row;    ///< solved row, −1 when constrained
  std::size_t at(Index i) const { return static_cast<std::size_t>(relevant.index_within_set(i)); }
  int owner(Index i) const {
    return static_cast<int>(std::upper_bound(owned_first.begin(), owned_first.end(), i) - owned_first.begin()) - 1;
  }
};

std::unique_ptr<RankDofs>& rank_dofs() {
  static std::unique_ptr<RankDofs> mine;
  return mine;
}

void RankDofs::distribute(const Problem& problem, bool curved) {
  const int ranks = mpi_ranks();
  Command start;
  start.kind = CommandKind::distribute;
  broadcast_command(start);
  rank_dofs().reset();  // an earlier solve's
  const bool deflate = problem.references.empty() && problem.teeth_nodes.empty() && !problem.clamped && problem.extra.empty();
  const std::vector<int> pieces = deflate ? piece_of_cell(problem.mesh) : std::vector<int>();
  Entries extra_k, extra_m;  // by extra index
  extra_entries(problem, 0, extra_k, extra_m);
  RankProblem own;
  Description own_description;
  std::string failure;
  {
    dealii::Triangulation<3> whole;  // rank 0's alone, for the split and the descriptions; freed here
    whole_triangulation(problem.mesh, whole);
    dealii::GridTools::partition_triangulation(static_cast<unsigned>(ranks), whole, dealii::SparsityTools::Partitioner::metis);
    const auto settings = dealii::TriangulationDescription::Settings::default_setting;
    for (int r = ranks; r-- > 0;) {  // rank 0's last
      Description d = dealii::TriangulationDescription::Utilities::create_description_from_triangulation(
          whole, solve_communicator(), settings, static_cast<unsigned>(r));
      RankProblem p = part_of(problem, curved, d, pieces, extra_k, extra_m, r);
      if (r == 0) {
        own = std::move(p), own_description = std::move(d);
        break;
      }
      Pack message;
      std::vector<char> bytes = dealii::Utilities::pack(d, false);
      problem_fields(message, std::as_const(p), bytes);
      try {
        send_message(message, r, kRankProblemTag, "the cells of rank " + std::to_string(r));
      } catch (const std::runtime_error& e) {
        failure = e.what();
        for (int rest = r - 1; rest > 0; --rest) send_no_message(rest, kRankProblemTag);
        break;
      }
    }
  }
  if (!all_have_parts(failure.empty())) throw std::runtime_error(failure);
  rank_dofs() = std::make_unique<RankDofs>(std::move(own), std::move(own_description));
  // every rank decided the same ties: the first error, if any, everywhere
  if (rank_dofs()->error_.kind != TieError::Kind::none) throw_tie_error(problem, rank_dofs()->error_);
}

void RankDofs::receive() {
  rank_dofs().reset();  // an earlier solve's
  RankProblem p;
  std::vector<char> bytes;
  bool received = true;
  try {
    Unpack message = receive_message(0, kRankProblemTag);
    problem_fields(message, p, bytes);
    if (!message.done()) throw std::logic_error("RankDofs: a problem of the wrong length");
  } catch (const std::runtime_error&) {
    received = false;  // rank 0 reports why
  }
  if (!all_have_parts(received) || !received) throw std::runtime_error("no part of the mesh");
  rank_dofs() = std::make_unique<RankDofs>(std::move(p), dealii::Utilities::unpack<Description>(bytes, false));
}

RankDofs::~RankDofs() = default;

RankDofs::RankDofs(RankProblem facts, Description description)
    : facts_(std::move(facts)), fe_(dealii::FE_SimplexP<3>(static_cast<unsigned>(facts_.order)), 3) {
  using namespace dealii;
  const MPI_Comm comm = solve_communicator();
  description.comm = comm;
  triangulation_ = std::make_unique<parallel::fullydistributed::Triangulation<3>>(comm);
  triangulation_->create_triangulation(description);
  dof_handler_.reinit(*triangulation_);
  dof_handler_.distribute_dofs(fe_);
  n_fe = dof_handler_.n_dofs();
  n_extra = facts_.n_extra;
  // this rank's cells in the order of facts_.cell (a rank without cells has one artificial cell)
  std::vector<std::pair<int, DoFHandler<3>::active_cell_iterator>> found;
  for (const auto& cell : dof_handler_.active_cell_iterators())
    if (!cell->is_artificial()) found.emplace_back(static_cast<int>(cell->id().get_coarse_cell_id()), cell);
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (found.size() != facts_.cell.size()) throw std::logic_error("RankDofs: the triangulation's cells are not the rank's");
  for (std::size_t c = 0; c < found.size(); ++c) {
    if (found[c].first != facts_.cell[c]) throw std::logic_error("RankDofs: the triangulation's cells are not the rank's");
    cells_.push_back(found[c].second);
  }
  seen_ = std::make_unique<Seen>();
  Seen& seen = *seen_;
  seen.owned = dof_handler_.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler_, seen.relevant);
  if (!seen.owned.is_contiguous()) throw std::logic_error("RankDofs: this rank's DoFs are not contiguous");
  const std::vector<Index> counts = Utilities::MPI::all_gather(comm, static_cast<Index>(seen.owned.n_elements()));
  seen.owned_first.assign(1, 0);
  for (const Index k : counts) seen.owned_first.push_back(seen.owned_first.back() + k);
  // the corners' mesh numbers (checked against deal.II's), the edge of each line, and each
  // coordinate's support point and component
  std::vector<int> mesh_vertex(triangulation_->n_vertices(), -1);
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const auto& cell = cells_[c];
    const int* corners = &facts_.vertices[4 * c];
    for (unsigned v = 0; v < 4; ++v) {
      int& m = mesh_vertex[cell->vertex_index(v)];
      if (m >= 0 && m != corners[v])
        throw std::logic_error("RankDofs: deal.II renumbered the vertices of cell " + std::to_string(facts_.cell[c] + 1));
      m = corners[v];
    }
    for (unsigned l = 0; l < 6; ++l) {
      const auto line = cell->line(l);
      const int a = mesh_vertex[line->vertex_index(0)], b = mesh_vertex[line->vertex_index(1)];
      int edge = -1;
      for (int e = 0; e < 6; ++e) {
        const int p = corners[kCellEdges[e][0]], q = corners[kCellEdges[e][1]];
        if ((p == a && q == b) || (p == b && q == a)) edge = e;
      }
      if (edge < 0) throw std::logic_error("RankDofs: a line of cell " + std::to_string(facts_.cell[c] + 1) + " is none of its edges");
      edge_of_line_.push_back(static_cast<unsigned char>(edge));
    }
  }
  const std::size_t relevant = seen.relevant.n_elements();
  seen.support.resize(relevant);
  seen.component.resize(relevant);
  std::vector<Index> local(fe_.n_dofs_per_cell());
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const auto& cell = cells_[c];
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) {
      const auto [component, base] = fe_.system_to_component_index(k);
      const std::size_t at = seen.at(local[k]);
      seen.component[at] = static_cast<unsigned char>(component);
      if (base < 4) {
        seen.support[at] = cell->vertex(base);
      } else if (facts_.curved) {
        const double* x = &facts_.mid_edge[18 * c + 3 * edge_of_line_[6 * c + base - 4]];
        seen.support[at] = Point<3>(x[0], x[1], x[2]);
      } else {
        const auto line = cell->line(base - 4);
        seen.support[at] = 0.5 * (line->vertex(0) + line->vertex(1));
      }
    }
  }
  seen.state.assign(relevant, kFree);
  tie(error_);
  if (error_.kind != TieError::Kind::none) return;
  number();
  motions_of_free_bodies();
}

/// The ties (ties.hpp) on this rank's own cells; each tied coordinate's node decided by its owner,
/// from every rank's claims on it; then the clamps, by the owner. The errors are decided on the
/// sums over all ranks, so every rank finds the same first one, in the order of the nodes as on
/// one process.
void RankDofs::tie(TieError& error) {
  using namespace dealii;
  Seen& seen = *seen_;
  const MPI_Comm comm = solve_communicator();
  const int n_nodes = static_cast<int>(facts_.nodes.size());
  std::vector<std::pair<Index, int>> claims;  // (coordinate, node)
  std::vector<char> bore_missing(static_cast<std::size_t>(n_nodes), 0);
  std::vector<Index> local(fe_.n_dofs_per_cell()), face_dofs;
  for (int t = 0; t < n_nodes; ++t) {
    const ReferenceNode& ref = facts_.nodes[static_cast<std::size_t>(t)];
    if (ref.tie == Tie::body || ref.tie == Tie::hub_zone) {
      for (const auto& cell : cells_)
        if (cell->is_locally_owned() && static_cast<int>(cell->material_id()) == ref.group) {
          cell->get_dof_indices(local);
          for (const Index i : local)
            if (holds_point(seen.support[seen.at(i)], ref)) claims.emplace_back(i, t);
        }
      continue;
    }
    std::vector<std::pair<DoFHandler<3>::active_cell_iterator, std::pair<unsigned, RadialFace>>> faces;
    for (const auto& cell : cells_) {
      if (!cell->is_locally_owned() || static_cast<int>(cell->material_id()) != ref.group) continue;
      for (const unsigned f : cell->face_indices())
        if (const auto face = radial_face(cell, f, ref)) faces.push_back({cell, {f, *face}});
    }
    double outer = 0.0, inner = 1e300;
    for (const auto& f : faces) outer = std::max(outer, f.second.second.r_max), inner = std::min(inner, f.second.second.r_min);
    outer = Utilities::MPI::max(outer, comm), inner = Utilities::MPI::min(inner, comm);
    if (no_bore(ref, inner, outer)) {
      bore_missing[static_cast<std::size_t>(t)] = 1;
      continue;
    }
    for (const auto& [cell, face] : faces) {
      if (!holds_face(face.second, ref, inner, outer)) continue;
      face_dofs.resize(fe_.n_dofs_per_face(face.first));
      cell->face(face.first)->get_dof_indices(face_dofs);
      for (const Index i : face_dofs) claims.emplace_back(i, t);
    }
  }
  // each claim to the coordinate's owner
  std::map<unsigned, std::vector<std::pair<Index, int>>> to_owner;
  const auto me = static_cast<unsigned>(mpi_rank());
  for (const auto& claim : claims) to_owner[static_cast<unsigned>(seen.owner(claim.first))].push_back(claim);
  std::vector<std::pair<Index, int>> mine = std::move(to_owner[me]);
  to_owner.erase(me);
  for (const auto& [from, list] : Utilities::MPI::some_to_some(comm, to_owner)) mine.insert(mine.end(), list.begin(), list.end());
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  // per node: its coordinates, their sum and their sum of squares about its centre; per
  // coordinate claimed twice, the later node and the earlier one
  std::vector<long long> count(static_cast<std::size_t>(n_nodes), 0);
  std::vector<double> sums(static_cast<std::size_t>(12 * n_nodes), 0.0);
  long long shared = LLONG_MAX;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const auto [i, t] = mine[k];
    const ReferenceNode& ref = facts_.nodes[static_cast<std::size_t>(t)];
    const Point<3>& x = seen.support[seen.at(i)];
    const double d[3] = {x[0] - ref.centre.x(), x[1] - ref.centre.y(), x[2] - ref.centre.z()};
    ++count[static_cast<std::size_t>(t)];
    double* s = &sums[static_cast<std::size_t>(12 * t)];
    for (int a = 0; a < 3; ++a) {
      s[a] += d[a];
      for (int b = 0; b < 3; ++b) s[3 + 3 * a + b] += d[a] * d[b];
    }
    if (k > 0 && mine[k - 1].first == i) {
      if (k < 2 || mine[k - 2].first != i)  // the second node to claim it, and the first
        shared = std::min(shared, static_cast<long long>(t) * n_nodes + mine[k - 1].second);
    } else {
      seen.state[seen.at(i)] = t;
    }
  }
  Utilities::MPI::sum(count, comm, count);
  Utilities::MPI::sum(sums, comm, sums);
  shared = Utilities::MPI::min(shared, comm);
  for (int t = 0; t < n_nodes && error.kind == TieError::Kind::none; ++t) {
    if (shared != LLONG_MAX && shared / n_nodes < t) break;  // a share comes first
    const auto u = static_cast<std::size_t>(t);
    if (bore_missing[u]) {
      error = {TieError::Kind::no_bore, t};
    } else if (count[u] == 0) {
      error = {TieError::Kind::no_node, t};
    } else {
      const double* s = &sums[12 * u];
      const Eigen::Vector3d sum(s[0], s[1], s[2]);
      const Eigen::Matrix3d squares = Eigen::Map<const Eigen::Matrix3d>(s + 3);
      if (!spans_a_plane(squares - sum * sum.transpose() / static_cast<double>(count[u]))) error = {TieError::Kind::on_one_line, t};
    }
  }
  if (error.kind == TieError::Kind::none && shared != LLONG_MAX)
    error = {TieError::Kind::shared, static_cast<int>(shared / n_nodes), static_cast<int>(shared % n_nodes)};
  if (error.kind != TieError::Kind::none || !facts_.clamps) return;
  const unsigned points = fe_.n_dofs_per_cell() / 3;  // the support points of a cell: corners, then edges
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    cells_[c]->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) {
      if (!seen.owned.is_element(local[k])) continue;
      int& state = seen.state[seen.at(local[k])];
      const unsigned base = fe_.system_to_component_index(k).second;
      const unsigned point = base < 4 ? base : 4 + edge_of_line_[6 * c + base - 4];
      if (state == kFree && facts_.clamped[points * c + point]) state = kClamped;
    }
  }
}

/// The solved rows: each rank's free coordinates in the order of its DoFs, rank after rank (an
/// exclusive scan), then the reference and extra rows; the states and rows of the ghosts from
/// their owners.
void RankDofs::number() {
  using namespace dealii;
  Seen& seen = *seen_;
  const MPI_Comm comm = solve_communicator();
  int free_here = 0, constrained_here = 0;
  for (const Index i : seen.owned) (seen.state[seen.at(i)] == kFree ? free_here : constrained_here) += 1;
  int first = 0;
  MPI_Exscan(&free_here, &first, 1, MPI_INT, MPI_SUM, comm);
  if (mpi_rank() == 0) first = 0;  // MPI_Exscan leaves rank 0's undefined
  n_free_ = Utilities::MPI::sum(free_here, comm);
  constrained = Utilities::MPI::sum(constrained_here, comm);
  n = n_free_ + n_extra;
  seen.row.assign(seen.relevant.n_elements(), -1);
  int next = first;
  for (const Index i : seen.owned)
    if (seen.state[seen.at(i)] == kFree) seen.row[seen.at(i)] = next++;
  firsts = Utilities::MPI::all_gather(comm, first);
  firsts.push_back(n);
  // the ghosts' states and rows from their owners (exact in doubles)
  LinearAlgebra::distributed::Vector<double> state(seen.owned, seen.relevant, comm), row(seen.owned, seen.relevant, comm);
  for (const Index i : seen.owned) state[i] = seen.state[seen.at(i)], row[i] = seen.row[seen.at(i)];
  state.update_ghost_values();
  row.update_ghost_values();
  for (const Index i : seen.relevant) {
    seen.state[seen.at(i)] = static_cast<int>(state[i]);
    seen.row[seen.at(i)] = static_cast<int>(row[i]);
  }
  // the split's counts on rank 0
  long long assembled = 0, shared = 0;
  std::vector<int> touched;
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const auto [here, counted] = roles(c, touched);
    assembled += here;
    shared += counted && touched.size() > 1;
  }
  const auto all = Utilities::MPI::gather(comm, assembled, 0);
  shared = Utilities::MPI::sum(shared, comm);
  if (mpi_rank() != 0) return;
  cells_per_rank = all;
  cells_on_several_ranks = shared;
  rows_per_rank = rows_of_each_rank(firsts);
}

/// Whether this rank assembles local cell c and whether it counts it: every rank whose rows the
/// cell touches assembles it, the first of them counts it; a cell without free coordinates (tied
/// or clamped whole), its owner. `touched`: those ranks, ascending.
std::pair<bool, bool> RankDofs::roles(std::size_t c, std::vector<int>& touched) const {
  const Seen& seen = *seen_;
  thread_local std::vector<Index> local;
  local.resize(fe_.n_dofs_per_cell());
  cells_[c]->get_dof_indices(local);
  touched.clear();
  for (const Index i : local)
    if (const int row = seen.row[seen.at(i)]; row >= 0) touched.push_back(rank_of_row(firsts, row));
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  if (touched.empty()) return {cells_[c]->is_locally_owned(), cells_[c]->is_locally_owned()};
  const int me = mpi_rank();
  return {std::binary_search(touched.begin(), touched.end(), me), touched.front() == me};
}

void RankDofs::append_map(Index i, CellMaps& maps) const {
  const Seen& seen = *seen_;
  const std::size_t at = seen.at(i);
  const int state = seen.state[at];
  if (state == kFree) {
    maps.index.push_back(seen.row[at]);
    maps.weight.push_back(1.0);
  } else if (state >= 0) {
    const ReferenceNode& ref = facts_.nodes[static_cast<std::size_t>(state)];
    for (const auto& [k, weight] : tie_line(seen.component[at], seen.support[at], ref)) {
      maps.index.push_back(n_free_ + ref.offset + k);
      maps.weight.push_back(weight);
    }
  }
  maps.start.push_back(static_cast<int>(maps.index.size()));
}

std::size_t RankDofs::n_seen() const { return seen_->relevant.n_elements(); }
std::size_t RankDofs::seen_at(Index i) const { return seen_->at(i); }
Index RankDofs::seen_coordinate(std::size_t at) const { return seen_->relevant.nth_index_in_set(at); }
int RankDofs::owner(Index i) const { return seen_->owner(i); }

CellBatch RankDofs::batch(bool assembled, std::vector<Index>* coordinates) const {
  const Seen& seen = *seen_;
  CellBatch b;
  b.order = facts_.order;
  b.curved = facts_.curved;
  b.solids = facts_.solids;
  b.reference_first = n_free_;
  b.maps.dofs = fe_.n_dofs_per_cell();
  std::vector<Index> local(b.maps.dofs);
  std::vector<int> touched;
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const auto [here, counted] = roles(c, touched);
    if (!(assembled ? here : counted)) continue;
    const auto& cell = cells_[c];
    b.group.push_back(static_cast<int>(cell->material_id()));
    b.cell_index.push_back(facts_.cell[c]);
    b.counted.push_back(counted);
    for (unsigned v = 0; v < 4; ++v) {
      for (unsigned d = 0; d < 3; ++d) b.corners.push_back(cell->vertex(v)[d]);
      b.vertices.push_back(facts_.vertices[4 * c + v]);
    }
    cell->get_dof_indices(local);
    if (b.curved)
      for (const Index i : local) b.positions.push_back(seen.support[seen.at(i)][seen.component[seen.at(i)]]);
    for (const Index i : local) append_map(i, b.maps);
    if (coordinates) coordinates->insert(coordinates->end(), local.begin(), local.end());
  }
  if (assembled && mpi_rank() == mpi_ranks() - 1) {  // the extra rows are the last rank's
    for (const auto& [from, to] : {std::pair{&facts_.extra_k, &b.extra_k}, std::pair{&facts_.extra_m, &b.extra_m}}) {
      *to = *from;
      for (int& r : to->row) r += n_free_;
      for (int& r : to->column) r += n_free_;
    }
  }
  return b;
}

void RankDofs::largest_values(const Eigen::MatrixXd& local, int first, const Eigen::MatrixXd& tail, std::vector<double>& value,
                              std::vector<double>& coordinate) const {
  const Seen& seen = *seen_;
  const auto modes = static_cast<std::size_t>(local.cols());
  value.assign(modes, 0.0);
  coordinate.assign(modes, -1.0);
  for (const Index i : seen.owned) {
    const std::size_t at = seen.at(i);
    const int state = seen.state[at];
    if (state == kClamped) continue;
    std::array<std::pair<int, double>, 3> line{};
    if (state >= 0) line = tie_line(seen.component[at], seen.support[at], facts_.nodes[static_cast<std::size_t>(state)]);
    for (std::size_t j = 0; j < modes; ++j) {
      double v = 0.0;
      if (state == kFree) {
        v = local(seen.row[at] - first, static_cast<Eigen::Index>(j));
      } else {
        const int offset = facts_.nodes[static_cast<std::size_t>(state)].offset;
        for (const auto& [k, weight] : line) v += tail(offset + k, static_cast<Eigen::Index>(j)) * weight;
      }
      if (std::abs(v) > std::abs(value[j])) value[j] = v, coordinate[j] = static_cast<double>(i);
    }
  }
}

/// For free bodies: the rigid-body motions of each connected piece about the mean of its support
/// points, this rank's rows, gathered on rank 0.
void RankDofs::motions_of_free_bodies() {
  using namespace dealii;
  if (!facts_.deflate || constrained > 0 || n_extra > 0) return;
  const Seen& seen = *seen_;
  const MPI_Comm comm = solve_communicator();
  int n_pieces = facts_.piece.empty() ? 0 : *std::max_element(facts_.piece.begin(), facts_.piece.end()) + 1;
  n_pieces = Utilities::MPI::max(n_pieces, comm);
  std::vector<int> piece_of(seen.relevant.n_elements(), 0);
  std::vector<Index> local(fe_.n_dofs_per_cell());
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    cells_[c]->get_dof_indices(local);
    for (const Index i : local) piece_of[seen.at(i)] = facts_.piece[c];
  }
  std::vector<double> sums(4 * static_cast<std::size_t>(n_pieces), 0.0);  // Σx, Σy, Σz, count
  for (const Index i : seen.owned) {
    const std::size_t at = seen.at(i);
    double* s = &sums[4 * static_cast<std::size_t>(piece_of[at])];
    for (int d = 0; d < 3; ++d) s[d] += seen.support[at][d];
    s[3] += 1.0;
  }
  Utilities::MPI::sum(sums, comm, sums);
  const int first = firsts[static_cast<std::size_t>(mpi_rank())];
  Eigen::MatrixXd mine = Eigen::MatrixXd::Zero(firsts[static_cast<std::size_t>(mpi_rank()) + 1] - first, 6 * n_pieces);
  for (const Index i : seen.owned) {
    const std::size_t at = seen.at(i);
    const int p = piece_of[at];
    const double* s = &sums[4 * static_cast<std::size_t>(p)];
    const double count = std::max(s[3], 1.0);
    const Point<3>& x = seen.support[at];
    const double d[3] = {x[0] - s[0] / count, x[1] - s[1] / count, x[2] - s[2] / count};
    const int k = seen.component[at], row = seen.row[at] - first;
    mine(row, 6 * p + k) = 1.0;
    // θ_a × d: about X (0, −d_z, d_y), about Y (d_z, 0, −d_x), about Z (−d_y, d_x, 0)
    const double rot[3][3] = {{0.0, -d[2], d[1]}, {d[2], 0.0, -d[0]}, {-d[1], d[0], 0.0}};
    for (int a = 0; a < 3; ++a) mine(row, 6 * p + 3 + a) = rot[a][k];
  }
  const bool root = mpi_rank() == 0;
  if (root) rigid_motions.resize(n, 6 * n_pieces);
  const std::vector<int> counts = rows_of_each_rank(firsts);
  for (int j = 0; j < 6 * n_pieces; ++j)
    MPI_Gatherv(mine.col(j).data(), static_cast<int>(mine.rows()), MPI_DOUBLE, root ? rigid_motions.col(j).data() : nullptr, counts.data(),
                firsts.data(), MPI_DOUBLE, 0, comm);
}

}  // namespace gearvib::fem
