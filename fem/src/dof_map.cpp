// The FE solve's coordinates: grid, DoFs, ties and the solved numbering (dof_map.hpp).
#include "dof_map.hpp"

#include <algorithm>
#include <cmath>

#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include "gearvib/core/error.hpp"
#include "gearvib/fem/mpi.hpp"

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
  if (mpi_ranks() > 1) partition();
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
}

/// Under mpirun: METIS splits the cells into one subdomain per rank (by their faces, equal
/// counts), and the FE coordinates are numbered subdomain by subdomain, so that rank r's block of
/// rows (row_split()) is the coordinates of its subdomain and only the cells along the
/// subdomains' interfaces touch two ranks' rows. A coordinate on an interface belongs to one of
/// its subdomains (deal.II's DoFTools::get_subdomain_association). The whole mesh stays on rank 0.
void DofMap::partition() {
  using namespace dealii;
  const auto ranks = static_cast<unsigned>(mpi_ranks());
  if (fields->triangulation.n_active_cells() < 2 * ranks) return;  // too few cells: the even split
  GridTools::partition_triangulation(ranks, fields->triangulation, SparsityTools::Partitioner::metis);
  DoFRenumbering::subdomain_wise(fields->dof_handler);
  std::vector<types::subdomain_id> owner(n_fe);
  DoFTools::get_subdomain_association(fields->dof_handler, owner);
  subdomain_first.assign(ranks + 1, n_fe);
  for (Index i = n_fe; i-- > 0;) {
    if (owner[i] >= ranks || (i + 1 < n_fe && owner[i] > owner[i + 1]))
      throw std::logic_error("partition: the FE coordinates are not numbered subdomain by subdomain");
    subdomain_first[owner[i]] = i;
  }
  subdomain_first[0] = 0;
  for (unsigned r = ranks; r-- > 1;) subdomain_first[r - 1] = std::min(subdomain_first[r - 1], subdomain_first[r]);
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
/// or those on the faces of its rim, a patch of its rim or its bore (faces on the body's boundary
/// or its interface with another body whose normal is radial about the body's axis, a line along
/// X through its centre). Throws io::InputError for a bore on a solid disc, for a body without
/// the surface, and for a tie whose points lie on one line (it cannot hold the rotation about it).
std::vector<DofMap::Index> DofMap::coupled_dofs(const ReferenceNode& ref) const {
  using namespace dealii;
  const auto& dof_handler = fields->dof_handler;
  const auto& fe = fields->fe;
  const std::string body = "body '" + problem_.mesh.groups[ref.group].name + "'";
  const std::string set_by = ref.key.empty() ? "" : " (" + ref.key + ")";
  const auto radius = [&](const Point<3>& p) { return std::hypot(p[1] - ref.centre.y(), p[2] - ref.centre.z()); };
  std::vector<Index> coupled, local(fe.n_dofs_per_cell());
  if (ref.tie == Tie::body || ref.tie == Tie::hub_zone) {
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (static_cast<int>(cell->material_id()) == ref.group) {
        cell->get_dof_indices(local);
        for (const auto i : local)
          if (ref.tie == Tie::body || radius(support[i]) <= ref.hub_radius * (1.0 + 1e-3)) coupled.push_back(i);
      }
  } else {
    struct Face {
      DoFHandler<3>::active_cell_iterator cell;
      unsigned face;
      double r_min, r_max, angle;
    };
    std::vector<Face> faces;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (static_cast<int>(cell->material_id()) != ref.group) continue;
      for (const unsigned f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary() && static_cast<int>(cell->neighbor(f)->material_id()) == ref.group) continue;
        const auto face = cell->face(f);
        const Tensor<1, 3> normal = cross_product_3d(face->vertex(1) - face->vertex(0), face->vertex(2) - face->vertex(0));
        const Point<3> centroid = face->center();
        Tensor<1, 3> radial;
        radial[1] = centroid[1] - ref.centre.y();
        radial[2] = centroid[2] - ref.centre.z();
        if (radial.norm() < 1e-12 || normal.norm() == 0.0) continue;
        if (std::abs(normal * radial) < 0.9 * normal.norm() * radial.norm()) continue;
        double r_min = 1e300, r_max = 0.0;
        for (unsigned v = 0; v < face->n_vertices(); ++v) {
          r_min = std::min(r_min, radius(face->vertex(v)));
          r_max = std::max(r_max, radius(face->vertex(v)));
        }
        faces.push_back({cell, f, r_min, r_max, std::atan2(radial[2], radial[1])});
      }
    }
    double outer = 0.0, inner = 1e300;
    for (const Face& f : faces) outer = std::max(outer, f.r_max), inner = std::min(inner, f.r_min);
    constexpr double kTolerance = 1e-3;  // relative; the nodes of a cylinder lie on it
    if (ref.tie == Tie::bore && !(inner < outer * (1.0 - kTolerance)))
      throw io::InputError(problem_.mesh.source + ": " + body + " has no bore (its only cylindrical face is its rim): use "
                           "coupling_surface = \"split\", \"rim\" or \"body\"", "fem.coupling_surface");
    const double patch_angle = std::atan2(ref.patch_point.z() - ref.centre.z(), ref.patch_point.y() - ref.centre.y());
    std::vector<Index> face_dofs;
    for (const Face& f : faces) {
      const bool on_rim = f.r_min >= outer * (1.0 - kTolerance);
      bool take = ref.tie == Tie::bore ? f.r_max <= inner * (1.0 + kTolerance) : on_rim;
      if (take && ref.tie == Tie::rim_patch)
        take = std::abs(std::remainder(f.angle - patch_angle, 2.0 * M_PI)) <= ref.patch_half_angle;
      if (!take) continue;
      face_dofs.resize(fe.n_dofs_per_face(f.face));
      f.cell->face(f.face)->get_dof_indices(face_dofs);
      coupled.insert(coupled.end(), face_dofs.begin(), face_dofs.end());
    }
  }
  std::sort(coupled.begin(), coupled.end());
  coupled.erase(std::unique(coupled.begin(), coupled.end()), coupled.end());
  const std::string refine = ref.tie == Tie::rim_patch ? "raise fem.patch_pitches or fem.curvature_elements, or choose a smaller element size"
                             : ref.tie == Tie::hub_zone ? "raise fem.hub_radius or choose a smaller element size"
                                                        : "check the mesh";
  if (coupled.empty())
    throw io::InputError(problem_.mesh.source + ": " + body + ": its " + to_string(ref.tie) + set_by + " holds no FE node to tie '" +
                             ref.name + "' to: " + refine,
                         ref.key);
  // The tied points must span a plane, or the node's rotation about their line is free.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto i : coupled) mean += Eigen::Vector3d(support[i][0], support[i][1], support[i][2]);
  mean /= static_cast<double>(coupled.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto i : coupled) {
    const Eigen::Vector3d d = Eigen::Vector3d(support[i][0], support[i][1], support[i][2]) - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  if (!(spread(1) > 1e-8 * spread(2)))
    throw io::InputError(problem_.mesh.source + ": " + body + ": the FE nodes of its " + to_string(ref.tie) + set_by +
                             " lie on one line, so the tie of '" + ref.name + "' cannot hold the rotation about it: " + refine,
                         ref.key);
  return coupled;
}

/// Reference nodes as RBE2 constraint lines u_i = u_R + θ_R × (x_i − c), and the clamps. The
/// input checks of the coupling geometry happen here, before any assembly.
void DofMap::tie_reference_nodes() {
  std::vector<int> owner(n_fe, -1);
  std::vector<const ReferenceNode*> nodes;
  for (const auto& r : problem_.references) nodes.push_back(&r);
  for (const auto& r : problem_.teeth_nodes) nodes.push_back(&r);
  for (std::size_t r = 0; r < nodes.size(); ++r) {
    const ReferenceNode& ref = *nodes[r];
    const Index base = n_fe + static_cast<Index>(ref.offset);
    for (const Index i : coupled_dofs(ref)) {
      if (owner[i] >= 0) {
        const ReferenceNode& other = *nodes[static_cast<std::size_t>(owner[i])];
        if (other.group == ref.group)
          throw io::InputError(problem_.mesh.source + ": body '" + problem_.mesh.groups[ref.group].name + "': its " + to_string(other.tie) +
                                   " and its " + to_string(ref.tie) + " share FE nodes" +
                                   (other.tie == Tie::hub_zone ? ": fem.hub_radius reaches the teeth; choose a smaller one" : ""),
                               other.tie == Tie::hub_zone ? "fem.hub_radius" : "");
        throw io::InputError(problem_.mesh.source + ": bodies '" + problem_.mesh.groups[other.group].name + "' and '" +
                             problem_.mesh.groups[ref.group].name + "' share nodes on their coupling surfaces");
      }
      owner[i] = static_cast<int>(r);
      const double rx = support[i][0] - ref.centre.x(), ry = support[i][1] - ref.centre.y(), rz = support[i][2] - ref.centre.z();
      constraints.add_line(i);
      switch (component[i]) {
        case 0:  // u_x + θ_y r_z − θ_z r_y
          constraints.add_entries(i, {{base + 0, 1.0}, {base + 4, rz}, {base + 5, -ry}});
          break;
        case 1:  // u_y + θ_z r_x − θ_x r_z
          constraints.add_entries(i, {{base + 1, 1.0}, {base + 5, rx}, {base + 3, -rz}});
          break;
        default:  // u_z + θ_x r_y − θ_y r_x
          constraints.add_entries(i, {{base + 2, 1.0}, {base + 3, ry}, {base + 4, -rx}});
      }
    }
  }
  if (problem_.clamped)
    for (Index i = 0; i < n_fe; ++i)
      if (owner[i] < 0 && problem_.clamped(Eigen::Vector3d(support[i][0], support[i][1], support[i][2]))) constraints.add_line(i);
  constraints.close();
}

/// Under mpirun: the first solved row of each rank, then n (assembled_rows.hpp). Rank r's rows
/// are the solved coordinates of METIS subdomain r (partition()); the last rank's also the
/// reference and extra coordinates, numbered after the FE ones.
std::vector<int> DofMap::row_split() const {
  const int ranks = mpi_ranks();
  if (subdomain_first.empty()) return even_row_split(n - n_extra, n, ranks);
  std::vector<int> firsts(static_cast<std::size_t>(ranks) + 1, n);
  firsts[0] = 0;
  int solved = 0;
  Index i = 0;
  for (int r = 1; r < ranks; ++r) {
    for (; i < subdomain_first[static_cast<std::size_t>(r)]; ++i) solved += reduced[i] >= 0;
    firsts[static_cast<std::size_t>(r)] = solved;
  }
  return firsts;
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
