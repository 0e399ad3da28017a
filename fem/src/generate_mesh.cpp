#include "gearvib/fem/generate_mesh.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <gmsh.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::fem {

namespace {

/// One Gmsh session per call; Gmsh keeps global state, so sessions never overlap.
class GmshSession {
 public:
  explicit GmshSession(bool verbose) {
    gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
    gmsh::option::setNumber("General.Terminal", verbose ? 1 : 0);
    gmsh::option::setNumber("General.Verbosity", verbose ? 5 : 1);
    gmsh::model::add("gearvib");
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

/// The sides of a hub zone's prism: flat faces, so that Gmsh's curvature sizing leaves the small
/// core alone (a cylinder there multiplies the cells of a coarse mesh).
constexpr int kHubSides = 8;

/// A solid or hollow cylinder as an OpenCASCADE volume; returns its tag. A solid one with a hub
/// zone is two volumes, a regular prism inscribed in the hub radius and the rest around it, fused
/// conformally (`core` receives the prism's tag), so that the zone has nodes on its edge.
int add_cylinder(const Cylinder& c, int* core = nullptr) {
  namespace occ = gmsh::model::occ;
  const int outer = occ::addCylinder(c.start.x(), c.start.y(), c.start.z(), c.length, 0, 0, c.outer_radius);
  if (c.inner_radius <= 0.0 && c.hub_radius > 0.0 && core) {
    std::vector<int> points, lines;
    for (int k = 0; k < kHubSides; ++k) {
      const double a = 2.0 * M_PI * k / kHubSides;
      points.push_back(occ::addPoint(c.start.x(), c.start.y() + c.hub_radius * std::cos(a), c.start.z() + c.hub_radius * std::sin(a)));
    }
    for (int k = 0; k < kHubSides; ++k) lines.push_back(occ::addLine(points[k], points[(k + 1) % kHubSides]));
    const int face = occ::addPlaneSurface({occ::addCurveLoop(lines)});
    gmsh::vectorpair extruded;
    occ::extrude({{2, face}}, c.length, 0, 0, extruded);
    int prism = -1;
    for (const auto& [dim, tag] : extruded)
      if (dim == 3) prism = tag;
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    occ::fragment({{3, outer}}, {{3, prism}}, out, map);
    if (prism < 0 || map.size() != 2 || map[1].size() != 1 || map[0].size() != 2)
      throw std::runtime_error("Gmsh: cutting the hub zone of " + c.group + " failed");
    *core = map[1].front().second;
    for (const auto& [dim, tag] : map[0])
      if (tag != *core) return tag;
  }
  if (c.inner_radius <= 0.0) return outer;
  const int inner = occ::addCylinder(c.start.x(), c.start.y(), c.start.z(), c.length, 0, 0, c.inner_radius);
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> map;
  occ::cut({{3, outer}}, {{3, inner}}, out, map);
  if (out.size() != 1) throw std::runtime_error("Gmsh: cutting the bore of " + c.group + " failed");
  return out.front().second;
}

/// The tags of the circles of the current model where a counter-shaft meets its discs: every
/// circle of a shaft's radius about that shaft's axis (the joint's corners on the disc faces,
/// the shaft's end inside each bore, the open bore's rim). OpenCASCADE's bounding boxes are
/// loose by its tolerances, hence the 1e-4 of the radius.
std::vector<int> shaft_corner_circles(const Layout& layout) {
  gmsh::vectorpair curves;
  gmsh::model::getEntities(curves, 1);
  std::vector<int> picked;
  for (const auto& [dim, tag] : curves) {
    std::string type;
    gmsh::model::getType(dim, tag, type);
    if (type != "Circle") continue;
    double x0, y0, z0, x1, y1, z1;
    gmsh::model::getBoundingBox(dim, tag, x0, y0, z0, x1, y1, z1);
    const double radius = 0.25 * ((y1 - y0) + (z1 - z0));
    for (const Cylinder& s : layout.shafts) {
      const double tolerance = 1e-4 * s.outer_radius;
      if (std::abs(radius - s.outer_radius) < tolerance && std::abs(0.5 * (y0 + y1) - s.start.y()) < tolerance &&
          std::abs(0.5 * (z0 + z1) - s.start.z()) < tolerance) {
        picked.push_back(tag);
        break;
      }
    }
  }
  return picked;
}

/// MeshOptions::corner_refinement: a background size field, corner_refinement x h at the
/// shaft-corner circles, growing linearly (slope 1/2) to h.
void grade_corners(const Layout& layout, const MeshOptions& options) {
  if (!(options.corner_refinement < 1.0)) return;
  const std::vector<int> circles = shaft_corner_circles(layout);
  if (circles.empty()) return;
  namespace field = gmsh::model::mesh::field;
  const double h = options.element_size, small = options.corner_refinement * h;
  constexpr double kGrowth = 0.5;  // size per distance
  double longest = 0.0;
  for (const Cylinder& s : layout.shafts) longest = std::max(longest, 2.0 * M_PI * s.outer_radius);
  const int distance = field::add("Distance");
  field::setNumbers(distance, "CurvesList", std::vector<double>(circles.begin(), circles.end()));
  // Sample points at a quarter of the small size, so the distance is exact to a few percent of it.
  field::setNumber(distance, "NumPointsPerCurve", std::clamp(std::ceil(4.0 * longest / small), 50.0, 1e5));
  const int threshold = field::add("Threshold");
  field::setNumber(threshold, "InField", distance);
  field::setNumber(threshold, "LcMin", small);
  field::setNumber(threshold, "LcMax", h);
  field::setNumber(threshold, "DistMin", small);
  field::setNumber(threshold, "DistMax", small + (h - small) / kGrowth);
  field::setAsBackgroundMesh(threshold);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
}

/// Builds the geometry and the mesh in the current Gmsh model; physical volume k+1 is group k
/// of `names` (bodies, then shafts).
void build(const Layout& layout, const MeshOptions& options, std::vector<std::string>& names) {
  namespace occ = gmsh::model::occ;
  std::vector<std::vector<int>> volumes;  // per group
  std::vector<int> body_volume;
  for (const Cylinder& c : layout.bodies) {
    names.push_back(c.group);
    int core = -1;
    body_volume.push_back(add_cylinder(c, &core));
    volumes.push_back({body_volume.back()});
    if (core >= 0) volumes.back().push_back(core);
  }
  for (std::size_t i = 0; i < layout.shafts.size(); ++i) {
    const Cylinder& s = layout.shafts[i];
    names.push_back(s.group);
    const int shaft = add_cylinder(s);
    // Fuse the shaft conformally with gear i (body 2i+1) and pinion i+1 (body 2i+2) only, so
    // that the discs of one mesh, which touch at the pitch point, stay apart.
    const int gear = static_cast<int>(2 * i + 1), pinion = static_cast<int>(2 * i + 2);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    occ::fragment({{3, shaft}}, {{3, body_volume[gear]}, {3, body_volume[pinion]}}, out, map);
    if (map.size() != 3) throw std::runtime_error("Gmsh: fusing " + s.group + " with its discs failed");
    std::vector<int> pieces[3];
    for (int k = 0; k < 3; ++k)
      for (const auto& [dim, tag] : map[k])
        if (dim == 3) pieces[k].push_back(tag);
    volumes.push_back(pieces[0]);
    volumes[gear] = pieces[1];
    volumes[pinion] = pieces[2];
  }
  occ::synchronize();
  for (std::size_t g = 0; g < names.size(); ++g) {
    const int tag = static_cast<int>(g) + 1;
    gmsh::model::addPhysicalGroup(3, volumes[g], tag);
    gmsh::model::setPhysicalName(3, tag, names[g]);
  }
  gmsh::option::setNumber("Mesh.MeshSizeMax", options.element_size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0.0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", options.curvature_elements);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  grade_corners(layout, options);
  // 2-D Delaunay rather than the default frontal-Delaunay: Gmsh 4.8's frontal mesher frees
  // memory it did not allocate on the n = 2 geometry (AddressSanitizer, intersectCurveSurface).
  gmsh::option::setNumber("Mesh.Algorithm", 5);
  gmsh::model::mesh::generate(3);
  if (options.order == 2) {
    gmsh::option::setNumber("Mesh.SecondOrderLinear", options.straight_edges ? 1 : 0);
    gmsh::model::mesh::setOrder(2);
  }
}

void check_options(const MeshOptions& options) {
  if (!(options.element_size > 0.0) || !std::isfinite(options.element_size))
    throw io::InputError("element size " + io::format_number(options.element_size) + ": must be greater than 0 m");
  if (options.order != 1 && options.order != 2)
    throw io::InputError("mesh order " + std::to_string(options.order) + ": must be 1 or 2");
  if (!(options.corner_refinement > 0.0 && options.corner_refinement <= 1.0))
    throw io::InputError("corner refinement " + io::format_number(options.corner_refinement) + ": must lie in (0, 1]");
}

template <typename F>
auto with_gmsh(const MeshOptions& options, F&& f) {
  check_options(options);
  GmshSession session(options.verbose);
  try {
    return f();
  } catch (const io::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("Gmsh failed to mesh the scene: ") + e.what());
  } catch (...) {
    std::string last;
    gmsh::logger::getLastError(last);
    throw std::runtime_error("Gmsh failed to mesh the scene: " + (last.empty() ? "unknown error" : last));
  }
}

}  // namespace

namespace {

/// The current Gmsh model's tetrahedra as MeshData (with their mid-edge nodes when order = 2).
/// `mid_tags` (when given) receives the Gmsh tag of each cell's mid-edge nodes, as mid_edge.
MeshData model_mesh(const std::vector<std::string>& names, int order, std::vector<std::array<std::size_t, 6>>* mid_tags = nullptr) {
  MeshData mesh;
  mesh.source = "the generated mesh";
  std::vector<std::size_t> node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, false, false);
  std::map<std::size_t, int> index;
  for (std::size_t k = 0; k < node_tags.size(); ++k) index[node_tags[k]] = static_cast<int>(k);
  const int type = order == 2 ? 11 : 4, per_cell = order == 2 ? 10 : 4;
  // MeshData::nodes holds the corner nodes, in Gmsh's order; Gmsh lists mid-edge nodes among them.
  std::vector<int> compact(node_tags.size(), -1);
  {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> tags, nodes;
    gmsh::model::mesh::getElements(types, tags, nodes, 3);
    for (std::size_t t = 0; t < types.size(); ++t)
      if (types[t] == type)
        for (std::size_t e = 0; e < tags[t].size(); ++e)
          for (int k = 0; k < 4; ++k) compact[static_cast<std::size_t>(index.at(nodes[t][per_cell * e + k]))] = 0;
    for (std::size_t k = 0; k < node_tags.size(); ++k)
      if (compact[k] == 0) {
        compact[k] = mesh.n_nodes();
        mesh.nodes.emplace_back(coords[3 * k], coords[3 * k + 1], coords[3 * k + 2]);
      }
  }
  const auto corner = [&](std::size_t tag) { return compact[static_cast<std::size_t>(index.at(tag))]; };
  for (std::size_t g = 0; g < names.size(); ++g) {
    mesh.groups.push_back({static_cast<int>(g) + 1, names[g]});
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(3, static_cast<int>(g) + 1, entities);
    for (int entity : entities) {
      std::vector<std::size_t> element_tags, element_nodes;
      gmsh::model::mesh::getElementsByType(type, element_tags, element_nodes, entity);
      for (std::size_t e = 0; e < element_tags.size(); ++e) {
        std::array<int, 4> cell{};
        for (int k = 0; k < 4; ++k) cell[k] = corner(element_nodes[per_cell * e + k]);
        mesh.cells.push_back(cell);
        mesh.cell_group.push_back(static_cast<int>(g));
        if (order != 2) continue;
        std::array<Eigen::Vector3d, 6> mid;
        std::array<std::size_t, 6> tags{};
        for (int m = 0; m < 6; ++m) {
          tags[m] = element_nodes[per_cell * e + kGmshMidEdgeNode[m]];
          const int k = index.at(tags[m]);
          mid[m] = Eigen::Vector3d(coords[3 * k], coords[3 * k + 1], coords[3 * k + 2]);
        }
        mesh.mid_edge.push_back(mid);
        if (mid_tags) mid_tags->push_back(tags);
        ++mesh.n_second_order_cells;
      }
    }
  }
  return mesh;
}

/// The current model's mesh, checked. Gmsh places the mid-edge nodes on the CAD surfaces; where
/// that folds a thin cell next to a curved face (2 of 35,150 cells on n = 2, det J down to
/// −1e-3 of the straight value), the edge farthest from straight is made straight in the model
/// too, so that the mesh written is the one solved. (Gmsh 4.8's optimisers, HighOrder,
/// HighOrderElastic and HighOrderFastCurving, left those two cells folded, the first throwing.)
MeshData checked_model_mesh(const std::vector<std::string>& names, const MeshOptions& options) {
  std::vector<std::array<std::size_t, 6>> mid_tags;
  MeshData mesh = model_mesh(names, options.order, &mid_tags);
  if (mesh.curved()) {
    const auto edges = straighten_folded_cells(mesh);
    if (!edges.empty()) {
      for (const auto& [c, e] : edges) {
        const Eigen::Vector3d& mid = mesh.mid_edge[static_cast<std::size_t>(c)][e];
        gmsh::model::mesh::setNode(mid_tags[static_cast<std::size_t>(c)][e], {mid.x(), mid.y(), mid.z()}, {});
      }
      if (options.verbose)
        std::fprintf(stderr, "gearvib: %zu curved edges made straight to unfold their cells\n", edges.size());
    }
  }
  check_mesh(mesh);
  return mesh;
}

}  // namespace

MeshData generate_mesh(const Layout& layout, const MeshOptions& options) {
  return with_gmsh(options, [&] {
    std::vector<std::string> names;
    build(layout, options, names);
    return checked_model_mesh(names, options);
  });
}

MeshData write_mesh(const Layout& layout, const MeshOptions& options, const std::string& path) {
  namespace fs = std::filesystem;
  const std::string extension = fs::path(path).extension().string();
  if (extension != ".msh" && extension != ".inp")
    throw io::InputError(path + ": the mesh file must end in .msh (Gmsh MSH 4.1) or .inp (Abaqus, for CalculiX)");
  // Gmsh picks the format from the extension, so the temporary file keeps it.
  const fs::path target(path);
  const fs::path temporary = target.parent_path() / (".gearvib-" + target.stem().string() + ".tmp" + extension);
  MeshData mesh = with_gmsh(options, [&] {
    std::vector<std::string> names;
    build(layout, options, names);
    MeshData written = checked_model_mesh(names, options);
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::option::setNumber("Mesh.SaveAll", 0);
    gmsh::write(temporary.string());
    return written;
  });
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw io::InputError(path + ": cannot write the mesh file");
  }
  return mesh;
}

}  // namespace gearvib::fem
