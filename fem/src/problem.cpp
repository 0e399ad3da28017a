// The FE problem of a scene: groups, materials, reference nodes and the lumped springs.
#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/fem/read_msh.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/mesh_spring.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"

namespace gearvib::fem {

MassProperties mass_properties(const MeshData& mesh, int group, double density,
                               const Eigen::Vector3d& about) {
  MassProperties p;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ρ r rᵀ dV about `about`
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  std::vector<CellQuadraturePoint> points;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    if (mesh.cell_group[c] != group) continue;
    if (!cell_is_straight(mesh, c)) {
      cell_quadrature(mesh, c, points);
      for (const CellQuadraturePoint& q : points) {
        const Eigen::Vector3d r = q.x - about;
        const double m = density * q.weight;
        second += m * r * r.transpose();
        first += m * r;
        p.mass += m;
      }
      continue;
    }
    const double m = density * signed_volume(mesh, c);
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d r = mesh.nodes[mesh.cells[c][k]] - about;
      s += r;
      sum += r * r.transpose();
    }
    // Exact for a linear tetrahedron: ∫ r rᵀ dV = V/20 (Σ r_a r_aᵀ + s sᵀ).
    second += m / 20.0 * (sum + s * s.transpose());
    first += m * s / 4.0;
    p.mass += m;
  }
  if (p.mass > 0.0) p.centroid = about + first / p.mass;
  p.inertia = second.trace() * Eigen::Matrix3d::Identity() - second;
  return p;
}

MeshData scene_mesh(const lumped::Scene& scene, const std::string& scene_source) {
  if (scene.fem.mesh_file) {
    MeshData mesh = io::read_msh(*scene.fem.mesh_file);
    if (!curved_geometry(scene)) mesh.make_straight();
    return mesh;
  }
  if (scene.material_only)
    throw io::InputError(scene_source + ": a scene of [material] only needs a mesh: give --mesh "
                         "FILE.msh or [fem] mesh_file");
  const Layout layout = make_layout(scene, scene_source);
  const MeshOptions options = scene_mesh_options(scene, layout);
  check_mesh_fits(layout, options.element_size, scene.fem.order, scene_source);
  return generate_mesh(layout, options);
}

namespace {

template <typename Enum>
Enum named(const std::string& field, const std::string& name) {
  if (const auto value = lumped::from_string<Enum>(name)) return *value;
  std::string list;
  for (const auto& n : lumped::names<Enum>()) list += (list.empty() ? "" : ", ") + n;
  io::require(false, "FemOverrides", field, "'" + name + "'", "must be one of " + list);
  return {};
}

}  // namespace

void apply_fem_overrides(const FemOverrides& o, lumped::Scene& scene) {
  io::require(o.modes >= 0 && o.modes <= 2000, "FemOverrides", "modes", std::to_string(o.modes), "must lie in 1..2000");
  io::require(o.order == 0 || o.order == 1 || o.order == 2, "FemOverrides", "order", std::to_string(o.order), "must be 1 or 2");
  io::require(std::isfinite(o.element_size) && o.element_size >= 0.0, "FemOverrides", "element_size",
              io::format_number(o.element_size), "must be > 0 m");
  io::require(o.corner_refinement == 0.0 || (o.corner_refinement > 0.0 && o.corner_refinement <= 1.0), "FemOverrides",
              "corner_refinement", io::format_number(o.corner_refinement), "must lie in (0, 1]");
  if (!o.mesh.empty()) scene.fem.mesh_file = o.mesh;
  if (o.modes > 0) scene.fem.modes = o.modes;
  if (o.order > 0) scene.fem.order = o.order;
  if (o.element_size > 0.0) scene.fem.element_size = o.element_size;
  if (o.corner_refinement > 0.0) scene.fem.corner_refinement = o.corner_refinement;
  if (!o.shaft_ends.empty()) scene.fem.shaft_ends = named<lumped::ShaftEnds>("shaft_ends", o.shaft_ends);
  if (!o.coupling.empty()) scene.fem.coupling_surface = named<lumped::CouplingSurface>("coupling", o.coupling);
  if (!o.geometry.empty()) scene.fem.geometry = named<lumped::Geometry>("geometry", o.geometry);
}

MeshedScene mesh_scene(const lumped::Scene& scene, const std::string& scene_source,
                       const std::function<void(const std::string&)>& progress) {
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const auto t0 = std::chrono::steady_clock::now();
  say(scene.fem.mesh_file ? "reading " + *scene.fem.mesh_file : "meshing the scene with Gmsh");
  MeshData mesh = scene_mesh(scene, scene_source);
  MeshedScene out;
  out.mesh_peak_mb = peak_rss_mb();
  out.mesh_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MeshStatistics statistics = mesh_statistics(mesh);
  say("mesh: " + std::to_string(mesh.n_nodes()) + " nodes, " + std::to_string(mesh.n_cells()) + " tetrahedra in " +
      std::to_string(mesh.groups.size()) + " bodies, edges " + io::format("%.3g", 1e3 * statistics.all.min_edge) + "-" +
      io::format("%.3g mm", 1e3 * statistics.all.max_edge) + ", worst quality " + io::format("%.3g", statistics.all.worst_quality) +
      io::format(" (%.3g s)", out.mesh_seconds));
  if (scene.fem.element_size && !scene.fem.mesh_file)
    if (std::string w = size_saturation_warning(*scene.fem.element_size, statistics); !w.empty())
      out.warnings.push_back(std::move(w));
  if (mesh.n_second_order_cells > 0 && !mesh.curved())
    say("note: " + std::to_string(mesh.n_second_order_cells) + " 10-node tetrahedra used as straight-sided (corner nodes only: " +
        (scene.fem.order == 1 ? "P1" : "[fem] geometry = \"straight\"") + ")");
  if (scene.fem.mesh_file && mesh.n_second_order_cells == 0 && curved_geometry(scene))
    say("note: " + *scene.fem.mesh_file + " holds 4-node tetrahedra: P2 on straight-sided cells (every round face a polygon), "
        "not the curved cells of the mesh gearvib makes from the scene; 'gearvib mesh --order 2' writes those");
  out.mesh_name = mesh_description(scene, scene_source);
  out.problem = make_problem(scene, std::move(mesh), scene_source);
  return out;
}

SceneSolution solve_scene(const lumped::Scene& scene, const std::string& scene_source, const SolveOptions& options,
                          const std::function<void(const std::string&)>& warn) {
  MeshedScene meshed = mesh_scene(scene, scene_source, options.progress);
  if (warn)
    for (const auto& w : meshed.warnings) warn(w);
  SceneSolution out;
  out.solution = solve(meshed.problem, options);
  out.solution.costs.insert(out.solution.costs.begin(), StageCost{"mesh", meshed.mesh_seconds, meshed.mesh_peak_mb});
  out.mesh_name = std::move(meshed.mesh_name);
  return out;
}

MeshOptions scene_mesh_options(const lumped::Scene& scene, const Layout& layout) {
  MeshOptions options;
  options.element_size = scene.fem.element_size.value_or(layout.default_element_size());
  options.curvature_elements = scene.fem.curvature_elements;
  options.corner_refinement = scene.fem.corner_refinement;
  options.order = curved_geometry(scene) ? 2 : 1;
  return options;
}

bool curved_geometry(const lumped::Scene& scene) {
  return scene.fem.order == 2 && scene.fem.geometry == lumped::Geometry::curved;
}

std::string fingerprint(const Problem& p) {
  std::uint64_t h = 1469598103934665603ull;
  const auto bytes = [&h](const void* data, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  const auto number = [&](double v) { bytes(&v, sizeof v); };
  const auto integer = [&](long long v) { bytes(&v, sizeof v); };
  const auto text = [&](const std::string& t) { integer(static_cast<long long>(t.size())), bytes(t.data(), t.size()); };
  const auto vector = [&](const Eigen::Vector3d& v) { bytes(v.data(), 3 * sizeof(double)); };
  integer(p.order);
  for (const auto& n : p.mesh.nodes) vector(n);
  for (const auto& c : p.mesh.cells) bytes(c.data(), c.size() * sizeof(int));
  bytes(p.mesh.cell_group.data(), p.mesh.cell_group.size() * sizeof(int));
  for (const auto& m : p.mesh.mid_edge)
    for (const auto& v : m) vector(v);
  for (const auto& m : p.materials) number(m.youngs_modulus), number(m.poisson_ratio), number(m.density);
  for (const auto* nodes : {&p.references, &p.teeth_nodes})
    for (const auto& r : *nodes) {
      text(r.name), integer(r.group), vector(r.centre), integer(static_cast<int>(r.tie)), integer(r.offset);
      number(r.hub_radius), vector(r.patch_point), number(r.patch_half_angle);
    }
  for (const auto& c : p.extra) text(c.label);
  bytes(p.extra_stiffness.data(), static_cast<std::size_t>(p.extra_stiffness.size()) * sizeof(double));
  bytes(p.extra_mass.data(), static_cast<std::size_t>(p.extra_mass.size()) * sizeof(double));
  for (const auto& v : p.gear_mesh_vectors) bytes(v.data(), static_cast<std::size_t>(v.size()) * sizeof(double));
  for (double k : p.gear_mesh_stiffness) number(k);
  integer(p.clamped ? 1 : 0);
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string mesh_description(const lumped::Scene& scene, const std::string& scene_source) {
  if (scene.fem.mesh_file) return *scene.fem.mesh_file;
  const Layout layout = make_layout(scene, scene_source);
  const MeshOptions options = scene_mesh_options(scene, layout);
  return "generated from " + scene_source + ", element size " + io::format("%.4g", options.element_size) + " m" +
         (scene.fem.element_size ? "" : " (default)") +
         (options.corner_refinement < 1.0 && !layout.shafts.empty()
              ? ", " + io::format("%.3g", options.corner_refinement) + " of it at the shaft-disc corners"
              : "");
}

MeshCost estimate_mesh_cost(const Layout& layout, double element_size, int order) {
  MeshCost c;
  c.cells = 4.0 * layout.volume() / (element_size * element_size * element_size);
  c.peak_bytes = c.cells * (order >= 2 ? 40e3 : order == 1 ? 4e3 : 500.0);
  return c;
}

void check_mesh_fits(const Layout& layout, double element_size, int order, const std::string& source) {
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  const MeshCost c = estimate_mesh_cost(layout, element_size, order);
  if (memory > 0.0 && c.peak_bytes > memory) {
    const std::string what = order >= 1 ? "for a P" + std::to_string(order) + " solve" : "to mesh";
    char line[320];
    std::snprintf(line, sizeof line,
                  ": element size %.4g m ([fem] element_size or a command's size option): at least %.3g cells, "
                  "%.3g GB %s, more than this machine's %.3g GB; choose a larger element size",
                  element_size, c.cells, c.peak_bytes / 1e9, what.c_str(), memory / 1e9);
    throw io::InputError(source + line);
  }
}

namespace {

/// Lowest flexible frequency of a free solid of this size: 5 c t / L² (t, L the smallest and
/// largest extents), between a slender beam's first bending and a block's first mode.
double free_body_estimate_hz(const MeshData& mesh, const lumped::Material& m) {
  Eigen::Vector3d lo = mesh.nodes.front(), hi = mesh.nodes.front();
  for (const auto& x : mesh.nodes) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const Eigen::Vector3d extent = hi - lo;
  const double c = std::sqrt(m.youngs_modulus / m.density);
  return 5.0 * c * extent.minCoeff() / (extent.maxCoeff() * extent.maxCoeff()) / (2.0 * M_PI);
}

/// Each body of the mesh where the scene puts it: its outermost node at the scene's outer radius
/// about the scene's axis (1 %), its axial extent on the scene's (5 % of the length), its
/// centroid on the axis (1 % of the radius). A mesh of another scene, or one written in other
/// units, would otherwise tie the wrong nodes without a word.
void check_mesh_matches_layout(const MeshData& mesh, const std::vector<const Cylinder*>& expected, const std::string& scene_source) {
  for (const Cylinder* c : expected) {
    const int g = mesh.group_index(c->group);
    std::vector<char> used(mesh.nodes.size(), 0);
    double volume = 0.0, r_max = 0.0, x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < mesh.n_cells(); ++k) {
      if (mesh.cell_group[static_cast<std::size_t>(k)] != g) continue;
      const double v = std::abs(signed_volume(mesh, k));
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (int node : mesh.cells[static_cast<std::size_t>(k)]) {
        mid += 0.25 * mesh.nodes[static_cast<std::size_t>(node)];
        if (used[static_cast<std::size_t>(node)]++) continue;
        const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(node)];
        r_max = std::max(r_max, std::hypot(x.y() - c->start.y(), x.z() - c->start.z()));
        x_lo = std::min(x_lo, x.x());
        x_hi = std::max(x_hi, x.x());
      }
      volume += v;
      centroid += v * mid;
    }
    if (!(volume > 0.0)) continue;  // check_mesh() refuses degenerate cells
    centroid /= volume;
    const std::string where = mesh.source + ": physical volume '" + c->group + "' ";
    const std::string units = r_max > 300.0 * c->outer_radius ? " (the mesh looks like millimetres: gearvib reads metres)" : "";
    const std::string hint = units.empty() ? ": a mesh of another scene? Mesh it again from " + scene_source : units;
    if (std::abs(r_max - c->outer_radius) > 0.01 * c->outer_radius)
      throw io::InputError(where + "reaches " + io::format("%.5g m", r_max) + " from its axis, where the scene " + scene_source +
                           " has its outer radius at " + io::format("%.5g m", c->outer_radius) +
                           " (pitch_radius, or outer_radius where the scene gives one)" + hint);
    const double tolerance = 0.05 * c->length;
    if (std::abs(x_lo - c->start.x()) > tolerance || std::abs(x_hi - (c->start.x() + c->length)) > tolerance)
      throw io::InputError(where + "spans x = " + io::format("%.5g", x_lo) + " .. " + io::format("%.5g m", x_hi) +
                           ", where the scene " + scene_source + " has it at " + io::format("%.5g", c->start.x()) + " .. " +
                           io::format("%.5g m", c->start.x() + c->length) + hint);
    const double off_axis = std::hypot(centroid.y() - c->start.y(), centroid.z() - c->start.z());
    if (off_axis > 0.01 * c->outer_radius)
      throw io::InputError(where + "has its centroid " + io::format("%.4g m", off_axis) + " off the axis the scene " + scene_source +
                           " gives it (y = " + io::format("%.5g", c->start.y()) + ", z = " + io::format("%.5g m", c->start.z()) + ")" + hint);
  }
}

}  // namespace

Problem make_problem(const lumped::Scene& calibrated, MeshData mesh, const std::string& scene_source) {
  // The FE model has its own solids: a scene's calibrated stiffness is for the lumped model only.
  lumped::Scene scene = calibrated;
  scene.calibration.reset();
  Problem p;
  p.order = scene.fem.order;
  p.source = scene_source;
  const auto fail = [&](const std::string& sentence) { throw io::InputError(mesh.source + ": " + sentence); };
  if (scene.material_only) {
    p.materials.assign(mesh.groups.size(), scene.material);
    for (std::size_t g = 0; g < mesh.groups.size(); ++g)
      if (mesh.n_cells_in(static_cast<int>(g)) == 0)
        fail("physical volume '" + mesh.groups[g].name + "' has no elements");
    p.expected_rigid = 6 * n_connected_pieces(mesh);
    p.frequency_estimate_hz = free_body_estimate_hz(mesh, scene.material);
    p.mesh = std::move(mesh);
    return p;
  }

  const Layout layout = make_layout(scene, scene_source);
  std::vector<const Cylinder*> expected;
  for (const Cylinder& c : layout.bodies) expected.push_back(&c);
  for (const Cylinder& c : layout.shafts) expected.push_back(&c);
  std::string names;
  for (const Cylinder* c : expected) names += (names.empty() ? "" : ", ") + c->group;
  p.materials.assign(mesh.groups.size(), scene.material);
  for (std::size_t g = 0; g < mesh.groups.size(); ++g) {
    const auto it = std::find_if(expected.begin(), expected.end(),
                                 [&](const Cylinder* c) { return c->group == mesh.groups[g].name; });
    if (it == expected.end())
      fail("physical volume '" + mesh.groups[g].name + "' is not a body of the scene " +
           scene_source + ", which has: " + names);
    p.materials[g] = (*it)->material;
  }
  for (const Cylinder* c : expected) {
    const int g = mesh.group_index(c->group);
    if (g < 0) fail("no physical volume '" + c->group + "': the scene " + scene_source + " needs " + names);
    if (mesh.n_cells_in(g) == 0) fail("physical volume '" + c->group + "' has no elements");
  }
  for (const Cylinder* c : expected)
    if (const int pieces = n_connected_pieces(mesh, mesh.group_index(c->group)); pieces > 1)
      fail("physical volume '" + c->group + "' is " + std::to_string(pieces) +
           " pieces that share no node: one body of the scene must be one solid (a duplicated or non-conforming part?)");
  check_mesh_matches_layout(mesh, expected, scene_source);
  // Each counter-shaft joins its two discs through shared nodes (a conforming mesh): a disc
  // that does not touch its shaft, or one meshed apart from it, would float free.
  for (std::size_t i = 0; i < layout.shafts.size(); ++i) {
    const int shaft = mesh.group_index(layout.shafts[i].group);
    for (const int b : {static_cast<int>(2 * i + 1), static_cast<int>(2 * i + 2)}) {
      const std::string& disc = layout.bodies[static_cast<std::size_t>(b)].group;
      if (const int shared = shared_nodes(mesh, mesh.group_index(disc), shaft); shared < 3)
        fail("physical volume '" + disc + "' shares " + std::to_string(shared) + " nodes with '" + layout.shafts[i].group +
             "', its counter-shaft: the disc does not touch its shaft or was meshed apart from it (one conforming mesh: "
             "Gmsh BooleanFragments)");
    }
  }

  const lumped::GearTrain train = lumped::make_gear_train(scene, lumped::EffectiveStiffness::ignored);
  const lumped::System springs = lumped::assemble_springs(train);
  p.extra = springs.full_coordinates;
  p.extra_mass = springs.mass;
  const bool split = scene.fem.coupling_surface == lumped::CouplingSurface::split;
  const int n_lumped = static_cast<int>(springs.full_coordinates.size());
  const int n_bodies = static_cast<int>(train.bodies.size());
  if (split) {
    // The mesh springs act on teeth nodes (6 coordinates per body after the lumped ones), the
    // rest on the bodies' hub nodes (the lumped coordinates).
    static constexpr const char* kComponent[] = {"u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z"};
    for (int b = 0; b < n_bodies; ++b)
      for (int c = 0; c < 6; ++c)
        p.extra.push_back({train.bodies[b].name + ".mesh_node." + kComponent[c], springs.full_coordinates[springs.body_offset[b] + c].family});
    p.extra_mass.conservativeResize(static_cast<Eigen::Index>(p.extra.size()));
    p.extra_mass.tail(6 * n_bodies).setZero();
  }
  p.extra_stiffness = Eigen::MatrixXd::Zero(p.extra_mass.size(), p.extra_mass.size());
  p.extra_stiffness.topLeftCorner(n_lumped, n_lumped) = lumped::assemble_springs(train, /*with_meshes=*/false).stiffness;
  for (int i = 0; i < train.n_meshes(); ++i) {
    // On the teeth nodes with split coupling, else on the bodies' only nodes.
    Eigen::VectorXd w = Eigen::VectorXd::Zero(p.extra_mass.size());
    w.segment<6>(split ? n_lumped + 6 * (2 * i) : springs.body_offset[2 * i]) = train.meshes[i].coupling.head<6>();
    w.segment<6>(split ? n_lumped + 6 * (2 * i + 1) : springs.body_offset[2 * i + 1]) = train.meshes[i].coupling.tail<6>();
    p.extra_stiffness.noalias() += train.meshes[i].stiffness * w * w.transpose();
    p.gear_mesh_vectors.push_back(w);
    p.gear_mesh_stiffness.push_back(train.meshes[i].stiffness);
    p.gear_mesh_bodies.push_back({{2 * i, 2 * i + 1}});
  }
  for (int b = 0; b < n_bodies; ++b) {
    const Cylinder& disc = layout.bodies[b];
    ReferenceNode r;
    r.name = train.bodies[b].name;
    r.group = mesh.group_index(disc.group);
    r.centre = layout.centres[b];
    r.offset = springs.body_offset[b];
    r.key = "fem.coupling_surface";
    const bool solid = !(disc.inner_radius > 0.0);
    switch (scene.fem.coupling_surface) {
      case lumped::CouplingSurface::split: r.tie = solid ? Tie::hub_zone : Tie::bore; break;
      case lumped::CouplingSurface::rim: r.tie = Tie::rim; break;
      case lumped::CouplingSurface::bore: r.tie = Tie::bore; break;
      case lumped::CouplingSurface::body: r.tie = Tie::body; break;
    }
    if (r.tie == Tie::bore && solid && !scene.fem.mesh_file)
      throw io::InputError(scene_source + ": fem.coupling_surface = \"" + lumped::to_string(scene.fem.coupling_surface) +
                               "\": body '" + disc.group + "' is a solid disc, it has no bore: use \"split\" (a hub zone), "
                               "\"rim\" or \"body\"",
                           "fem.coupling_surface");
    if (r.tie == Tie::hub_zone) {
      r.key = "fem.hub_radius";
      r.hub_radius = disc.hub_radius;
    }
    p.extra_mass.segment<6>(r.offset).setZero();  // the body's mass is in its solid
    p.references.push_back(r);
    if (!split) continue;
    ReferenceNode m = r;
    m.name = r.name + ".mesh_node";
    m.offset = n_lumped + 6 * b;
    m.key = "fem.mesh_tie";
    m.tie = scene.fem.mesh_tie == lumped::MeshTie::rim ? Tie::rim : Tie::rim_patch;
    if (m.tie == Tie::rim_patch) {
      const lumped::GearPair& pair = scene.meshes[static_cast<std::size_t>(b / 2)];
      const lumped::Body& body = train.bodies[b];
      const int gamma = pair.rotation == lumped::Rotation::cw ? 1 : -1;
      const double transverse = lumped::mesh_angles(pair.pressure_angle * M_PI / 180.0, pair.helix_angle * M_PI / 180.0,
                                                    pair.position_angle * M_PI / 180.0, gamma)
                                    .transverse_pressure;
      const double base_pitch = 2.0 * M_PI * body.pitch_radius * std::cos(transverse) / body.teeth;
      m.key = "fem.patch_pitches";
      m.patch_point = train.meshes[static_cast<std::size_t>(b / 2)].pitch_point;
      m.patch_half_angle = scene.fem.patch_pitches * base_pitch / disc.outer_radius;
      if (!(m.patch_half_angle < M_PI))
        throw io::InputError(scene_source + ": fem.patch_pitches = " + io::format_number(scene.fem.patch_pitches) +
                                 ": the mesh patch of '" + disc.group + "' (" + io::format("%.4g", 2.0 * scene.fem.patch_pitches * base_pitch) +
                                 " m of arc, 2 x patch_pitches base pitches of " + io::format("%.4g", base_pitch) +
                                 " m) is wider than its rim (" + io::format("%.4g", 2.0 * M_PI * disc.outer_radius) + " m)",
                             "fem.patch_pitches");
    }
    p.teeth_nodes.push_back(m);
  }
  // The lumped model of the same scene (Timoshenko shafts) gives the rigid-body count of the
  // structure and the first flexible frequency for the shift.
  const lumped::ModalResult lumped_modes =
      lumped::solve_modes(lumped::assemble(lumped::make_gear_train(lumped::with_shaft_model(scene, lumped::ShaftModel::timoshenko), lumped::EffectiveStiffness::ignored)));
  p.expected_rigid = lumped_modes.n_rigid;
  if (lumped_modes.n_rigid < lumped_modes.n_modes())
    p.frequency_estimate_hz = lumped_modes.frequencies_hz(lumped_modes.n_rigid);
  p.mesh = std::move(mesh);
  return p;
}

}  // namespace gearvib::fem
