// The FE solve's coordinates: grid, DoFs, ties and the solved numbering (dof_map.hpp).
#include "dof_map.hpp"

#include <algorithm>
#include <cmath>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/grid/tria.h>

#include "gearvib/core/error.hpp"
#include "ties.hpp"

namespace gearvib::fem {

using dealii::Point;

/// The triangulation, the DoFs, their support points and displacement components; the ties and
/// the solved numbering.
DofMap::DofMap(const Problem& problem, bool curved) : problem_(problem) {
  using namespace dealii;
  fields = std::make_shared<Discretisation>(problem_.order);
  std::vector<Point<3>> vertices;
  vertices.reserve(problem_.mesh.nodes.size());
  for (const auto& x : problem_.mesh.nodes) vertices.emplace_back(x.x(), x.y(), x.z());
  std::vector<CellData<3>> cells(problem_.mesh.cells.size(), CellData<3>(4));
  for (std::size_t c = 0; c < problem_.mesh.cells.size(); ++c) {
    for (int k = 0; k < 4; ++k) cells[c].vertices[k] = static_cast<unsigned>(problem_.mesh.cells[c][k]);
    cells[c].material_id = static_cast<types::material_id>(problem_.mesh.cell_group[c]);
  }
  fields->triangulation.create_triangulation(vertices, cells, SubCellData());
  DoFHandler<3>& dof_handler = fields->dof_handler;
  dof_handler.reinit(fields->triangulation);
  dof_handler.distribute_dofs(fields->fe);
  const auto& fe = fields->fe;
  n_fe = dof_handler.n_dofs();
  if (curved) make_curved_mapping();
  n_extra = static_cast<int>(problem_.extra.size());
  n_total = n_fe + static_cast<Index>(n_extra);
  support.resize(n_fe);
  DoFTools::map_dofs_to_support_points(fields->mapping(), dof_handler, support);
  local_component.resize(fe.n_dofs_per_cell());
  for (unsigned k = 0; k < local_component.size(); ++k) local_component[k] = fe.system_to_component_index(k).first;
  component.assign(n_fe, 0);
  std::vector<Index> local(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) component[local[k]] = local_component[k];
  }
  tie_reference_nodes();
  reduced.assign(n_total, -1);
  for (Index i = 0; i < n_total; ++i)
    if (!constraints.is_constrained(i)) reduced[i] = n++;
  constrained = static_cast<int>(constraints.n_constraints());
}

/// The isoparametric map of curved P2 cells: MappingFEField on the displacement's own P2 space,
/// whose vector holds each support point's position, the cell's corner node or the mid-edge
/// node of the line it lies on. Each line is matched to the mesh cell's edge by its two end
/// vertices, not by the local numbering (Gmsh's Tet10 and deal.II's P2 order the edges apart).
void DofMap::make_curved_mapping() {
  using namespace dealii;
  const auto& fe = fields->fe;
  auto& positions = fields->positions;
  positions.reinit(n_fe);
  std::vector<Index> local(fe.n_dofs_per_cell());
  for (const auto& cell : fields->dof_handler.active_cell_iterators()) {
    const auto c = static_cast<std::size_t>(cell->active_cell_index());
    const std::array<int, 4>& corners = problem_.mesh.cells[c];
    for (unsigned v = 0; v < 4; ++v)
      if (cell->vertex_index(v) != static_cast<unsigned>(corners[v]))
        throw std::logic_error("curved mapping: deal.II renumbered the vertices of cell " + std::to_string(c + 1));
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) {
      const auto [component, base] = fe.system_to_component_index(k);
      double x = 0.0;
      if (base < 4) {
        x = problem_.mesh.nodes[static_cast<std::size_t>(corners[base])](component);
      } else {
        const auto line = cell->line(base - 4);
        const unsigned a = line->vertex_index(0), b = line->vertex_index(1);
        int edge = -1;
        for (int e = 0; e < 6; ++e) {
          const auto p = static_cast<unsigned>(corners[kCellEdges[e][0]]), q = static_cast<unsigned>(corners[kCellEdges[e][1]]);
          if ((p == a && q == b) || (p == b && q == a)) edge = e;
        }
        if (edge < 0) throw std::logic_error("curved mapping: a line of cell " + std::to_string(c + 1) + " is none of its edges");
        x = problem_.mesh.mid_edge[c][static_cast<std::size_t>(edge)](component);
      }
      positions[local[k]] = x;
    }
  }
  fields->curved = std::make_unique<MappingFEField<3, 3, Vector<double>>>(fields->dof_handler, positions);
}

/// The FE coordinates tied to `ref`: every coordinate of its body, those within its hub radius,
/// or those on the faces of its rim, a patch of its rim or its bore (ties.hpp). Throws
/// io::InputError for a bore on a solid disc, for a body without the surface, and for a tie whose
/// points lie on one line (it cannot hold the rotation about it).
std::vector<DofMap::Index> DofMap::coupled_dofs(const ReferenceNode& ref, int node) const {
  using namespace dealii;
  const auto& dof_handler = fields->dof_handler;
  const auto& fe = fields->fe;
  std::vector<Index> coupled, local(fe.n_dofs_per_cell());
  if (ref.tie == Tie::body || ref.tie == Tie::hub_zone) {
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (static_cast<int>(cell->material_id()) == ref.group) {
        cell->get_dof_indices(local);
        for (const auto i : local)
          if (holds_point(support[i], ref)) coupled.push_back(i);
      }
  } else {
    std::vector<std::pair<DoFHandler<3>::active_cell_iterator, std::pair<unsigned, RadialFace>>> faces;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (static_cast<int>(cell->material_id()) != ref.group) continue;
      for (const unsigned f : cell->face_indices())
        if (const auto face = radial_face(cell, f, ref)) faces.push_back({cell, {f, *face}});
    }
    double outer = 0.0, inner = 1e300;
    for (const auto& f : faces) outer = std::max(outer, f.second.second.r_max), inner = std::min(inner, f.second.second.r_min);
    if (no_bore(ref, inner, outer)) throw_tie_error(problem_, {TieError::Kind::no_bore, node});
    std::vector<Index> face_dofs;
    for (const auto& [cell, face] : faces) {
      if (!holds_face(face.second, ref, inner, outer)) continue;
      face_dofs.resize(fe.n_dofs_per_face(face.first));
      cell->face(face.first)->get_dof_indices(face_dofs);
      coupled.insert(coupled.end(), face_dofs.begin(), face_dofs.end());
    }
  }
  std::sort(coupled.begin(), coupled.end());
  coupled.erase(std::unique(coupled.begin(), coupled.end()), coupled.end());
  if (coupled.empty()) throw_tie_error(problem_, {TieError::Kind::no_node, node});
  // The tied points must span a plane, or the node's rotation about their line is free.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto i : coupled) mean += Eigen::Vector3d(support[i][0], support[i][1], support[i][2]);
  mean /= static_cast<double>(coupled.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto i : coupled) {
    const Eigen::Vector3d d = Eigen::Vector3d(support[i][0], support[i][1], support[i][2]) - mean;
    scatter += d * d.transpose();
  }
  if (!spans_a_plane(scatter)) throw_tie_error(problem_, {TieError::Kind::on_one_line, node});
  return coupled;
}

/// Reference nodes as RBE2 constraint lines u_i = u_R + θ_R × (x_i − c), and the clamps. The
/// input checks of the coupling geometry happen here, before any assembly.
void DofMap::tie_reference_nodes() {
  std::vector<int> owner(n_fe, -1);
  const std::vector<const ReferenceNode*> nodes = tied_nodes(problem_);
  for (std::size_t r = 0; r < nodes.size(); ++r) {
    const ReferenceNode& ref = *nodes[r];
    const Index base = n_fe + static_cast<Index>(ref.offset);
    for (const Index i : coupled_dofs(ref, static_cast<int>(r))) {
      if (owner[i] >= 0) throw_tie_error(problem_, {TieError::Kind::shared, static_cast<int>(r), owner[i]});
      owner[i] = static_cast<int>(r);
      constraints.add_line(i);
      for (const auto& [k, weight] : tie_line(component[i], support[i], ref)) constraints.add_entry(i, base + static_cast<Index>(k), weight);
    }
  }
  if (problem_.clamped)
    for (Index i = 0; i < n_fe; ++i)
      if (owner[i] < 0 && problem_.clamped(Eigen::Vector3d(support[i][0], support[i][1], support[i][2]))) constraints.add_line(i);
  constraints.close();
}

/// How the local coordinates of each cell (in the order of the active cells) enter the solved
/// ones: tied coordinates through their RBE2 lines, clamped ones into none.
CellMaps DofMap::cell_maps() const {
  CellMaps maps;
  maps.dofs = fields->fe.n_dofs_per_cell();
  const std::size_t entries = static_cast<std::size_t>(fields->triangulation.n_active_cells()) * maps.dofs;
  maps.start.reserve(entries + 1);
  maps.index.reserve(entries);
  maps.weight.reserve(entries);
  std::vector<Index> local(maps.dofs);
  for (const auto& cell : fields->dof_handler.active_cell_iterators()) append_cell_map(cell, local, maps);
  return maps;
}

void DofMap::append_cell_map(const dealii::DoFHandler<3>::active_cell_iterator& cell, std::vector<Index>& local, CellMaps& maps) const {
  cell->get_dof_indices(local);
  for (const Index i : local) {
    if (reduced[i] >= 0) {
      maps.index.push_back(reduced[i]);
      maps.weight.push_back(1.0);
    } else if (const auto* line = constraints.get_constraint_entries(i)) {
      for (const auto& [column, weight] : *line) {
        if (reduced[column] < 0) throw std::logic_error("cell_maps: coordinate " + std::to_string(i) + " is tied to a constrained one");
        maps.index.push_back(reduced[column]);
        maps.weight.push_back(weight);
      }
    }
    maps.start.push_back(static_cast<int>(maps.index.size()));
  }
}


/// The rigid-body motions of each connected piece of free elastic bodies about the mean of its
/// support points (solved coordinates × 6 pieces).
Eigen::MatrixXd DofMap::free_body_motions() const {
  const std::vector<int> piece = piece_of_cell(problem_.mesh);
  const int n_pieces = piece.empty() ? 0 : *std::max_element(piece.begin(), piece.end()) + 1;
  std::vector<int> piece_of_dof(n_fe, 0);
  std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(n_pieces), Eigen::Vector3d::Zero());
  std::vector<int> count_of(static_cast<std::size_t>(n_pieces), 0);
  std::vector<Index> local(fields->fe.n_dofs_per_cell());
  int c = 0;
  for (const auto& cell : fields->dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (const auto i : local) piece_of_dof[i] = piece[static_cast<std::size_t>(c)];
    ++c;
  }
  for (Index i = 0; i < n_fe; ++i) {
    const auto p = static_cast<std::size_t>(piece_of_dof[i]);
    centre[p] += Eigen::Vector3d(support[i][0], support[i][1], support[i][2]);
    ++count_of[p];
  }
  for (int p = 0; p < n_pieces; ++p) centre[static_cast<std::size_t>(p)] /= std::max(count_of[static_cast<std::size_t>(p)], 1);
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(n, 6 * n_pieces);
  for (Index i = 0; i < n_fe; ++i) {
    const int p = piece_of_dof[i];
    const auto& g = centre[static_cast<std::size_t>(p)];
    const double d[3] = {support[i][0] - g.x(), support[i][1] - g.y(), support[i][2] - g.z()};
    const int k = static_cast<int>(component[i]), row = reduced[i];
    rigid(row, 6 * p + k) = 1.0;
    // θ_a × d: about X (0, −d_z, d_y), about Y (d_z, 0, −d_x), about Z (−d_y, d_x, 0)
    const double rot[3][3] = {{0.0, -d[2], d[1]}, {d[2], 0.0, -d[0]}, {-d[1], d[0], 0.0}};
    for (int a = 0; a < 3; ++a) rigid(row, 6 * p + 3 + a) = rot[a][k];
  }
  return rigid;
}

}  // namespace gearvib::fem
