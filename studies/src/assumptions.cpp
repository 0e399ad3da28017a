#include "gearvib/studies/assumptions.hpp"

#include <array>
#include <cmath>
#include <map>

#include <Eigen/Cholesky>

#include "gearvib/core/format.hpp"
#include "gearvib/lumped/calibration.hpp"
#include "gearvib/lumped/effective.hpp"
#include "gearvib/lumped/timoshenko.hpp"

namespace gearvib::studies {

Component countershaft_component(int i) { return {Component::Kind::countershaft, i, "countershaft" + std::to_string(i + 1)}; }
Component body_component(Component::Kind kind, int b, const std::string& body_name) {
  const std::string name = kind == Component::Kind::gear_disc          ? body_name + " disc"
                           : kind == Component::Kind::bearings_of_body ? "bearings of " + body_name
                           : kind == Component::Kind::hub_path         ? body_name + " hub path"
                                                                       : body_name;
  return {kind, b, name};
}
Component mesh_component(int i) { return {Component::Kind::mesh, i, "mesh " + std::to_string(i + 1)}; }
Component bearings_component() { return {Component::Kind::bearings, -1, "bearings"}; }
Component engine_and_load_component() { return {Component::Kind::engine_and_load, -1, "engine and load"}; }

const char* to_string(Direction d) {
  switch (d) {
    case Direction::axial: return "axial";
    case Direction::radial: return "radial";
    case Direction::tilt: return "tilt";
    case Direction::torsion: return "torsion";
    case Direction::bending: return "bending";
    case Direction::line_of_action: return "line of action";
    case Direction::body_to_teeth: return "body to teeth";
    case Direction::deformation: return "deformation";
  }
  return "";
}

bool is_translational(Direction d) {
  return d == Direction::axial || d == Direction::bending || d == Direction::line_of_action || d == Direction::body_to_teeth ||
         d == Direction::radial;
}

namespace {

/// The scene's `[effective]` factors on the rows they change: the lumped model then takes those
/// stiffnesses as effective ones and the FE model the values as written, so the rows differ.
void note_effective_factors(const lumped::Scene& scene, std::vector<Assumption>& rows) {
  using Kind = lumped::StiffnessKey::Kind;
  std::map<std::size_t, std::string> notes;  // row → "EI x1.06, …"
  for (const auto& [path, factor] : scene.effective.factors) {
    const lumped::StiffnessKey key = lumped::stiffness_key(scene, path);
    const auto row_of = [&](Component::Kind kind, int index) {
      for (std::size_t r = 0; r < rows.size(); ++r)
        if (rows[r].component.kind == kind && (index < 0 || rows[r].component.index == index)) return r;
      return rows.size();
    };
    std::size_t r = rows.size();
    std::string what = path;
    switch (key.kind) {
      case Kind::shaft_axial: r = row_of(Component::Kind::countershaft, key.index), what = "EA"; break;
      case Kind::shaft_torsion: r = row_of(Component::Kind::countershaft, key.index), what = "GJ"; break;
      case Kind::shaft_bending: r = row_of(Component::Kind::countershaft, key.index), what = "EI"; break;
      case Kind::mesh: r = row_of(Component::Kind::mesh, key.index), what = "k_m"; break;
      case Kind::bearing:
        r = row_of(Component::Kind::bearings, -1);
        what = (key.index % 2 ? "gear" : "pinion") + std::to_string(key.index / 2 + 1) + " " + path.substr(path.rfind("bearing.") + 8);
        break;
      case Kind::engine: case Kind::load: r = row_of(Component::Kind::engine_and_load, -1), what = path.substr(0, path.find('.')); break;
    }
    if (r < rows.size()) notes[r] += (notes[r].empty() ? "" : ", ") + what + " x" + io::format("%.4g", factor);
  }
  for (const auto& [r, note] : notes) {
    Assumption& row = rows[r];
    row.lumped += "; [effective] " + note;
    row.difference += std::string(row.difference.empty() ? "" : "; ") +
                      "effective stiffnesses in the lumped model ([effective] " + note + "), as written in the FE";
    row.differs = true;
  }
}

}  // namespace

std::vector<Assumption> model_assumptions(const lumped::Scene& scene) {
  std::vector<Assumption> a;
  const auto& fem = scene.fem;
  const std::string fe_solid = fem.mesh_file ? "elastic solid of the mesh file (P" + std::to_string(fem.order) + " tetrahedra)"
                                             : "elastic solid (P" + std::to_string(fem.order) + " tetrahedra)";
  for (std::size_t i = 0; i < scene.countershafts.size(); ++i) {
    const auto& s = scene.countershafts[i];
    const bool rigid = s.model == lumped::ShaftModel::rigid;
    a.push_back({countershaft_component(static_cast<int>(i)),
                 rigid ? "quasi-rigid link: rigid in bending and tilt, axial EA/L and torsional GJ/L springs"
                       : "Timoshenko beam, " + std::to_string(s.elements) + " element" + (s.elements > 1 ? "s" : ""),
                 fe_solid + (fem.mesh_file ? "" : std::string(", shaft ends ") + lumped::to_string(fem.shaft_ends)), rigid,
                 rigid ? "quasi-rigid in the lumped model, elastic in the FE" : ""});
    if (scene.calibration) a.back().lumped = "calibrated: the FE solids' condensed stiffness (" + scene.calibration->source + ")";
  }
  const bool split = fem.coupling_surface == lumped::CouplingSurface::split;
  const std::string teeth = fem.mesh_tie == lumped::MeshTie::rim
                                ? "the whole rim"
                                : "a rim patch of +/-" + io::format("%g", fem.patch_pitches) + " base pitch over the face width at the pitch point";
  for (std::size_t i = 0; i < scene.meshes.size(); ++i)
    for (const bool is_gear : {false, true}) {
      const std::string name = (is_gear ? "gear" : "pinion") + std::to_string(i + 1);
      const bool on_shaft = (is_gear && i + 1 < scene.meshes.size()) || (!is_gear && i > 0);
      const auto& g = is_gear ? scene.meshes[i].gear : scene.meshes[i].pinion;
      const bool solid = !on_shaft && !(g.bore_radius.value_or(0.0) > 0.0);
      const std::string hub = solid ? "a hub zone r <= " + (fem.hub_radius ? io::format("%g", *fem.hub_radius) + " m" : std::string("r_o/4"))
                                    : std::string("its bore");
      std::string fe;
      if (fem.coupling_surface == lumped::CouplingSurface::body)
        fe = "rigid: every node tied to its reference node";
      else if (split)
        fe = "elastic disc: bearings on a hub node tied to " + hub + ", the mesh spring on a mesh node tied to " + teeth + " (RBE2)";
      else
        fe = std::string("elastic disc; its ") + lumped::to_string(fem.coupling_surface) + " tied rigidly (RBE2) to its reference node";
      a.push_back({body_component(Component::Kind::gear_body, static_cast<int>(2 * i) + (is_gear ? 1 : 0), name), scene.calibration ? "calibrated: rigid body (6 coordinates), the FE discs' compliance in series with each mesh"
                                           : "rigid body (6 coordinates)",
                   fe, fem.coupling_surface != lumped::CouplingSurface::body,
                   split ? "rigid in the lumped model, an elastic disc between hub and teeth in the FE"
                         : std::string("rigid in the lumped model, an elastic disc tied at its ") + lumped::to_string(fem.coupling_surface) + " in the FE"});
    }
  const bool through_disc = fem.coupling_surface == lumped::CouplingSurface::rim;
  a.push_back({bearings_component(), "springs on each body's own coordinates",
               split ? std::string("the same springs on each body's hub node (its bore or hub zone)")
                     : std::string("the same springs on each reference node, so every bearing load passes through the tied ") +
                           lumped::to_string(fem.coupling_surface),
               through_disc, "in the FE every bearing load passes through the rim tie and the disc"});
  for (std::size_t i = 0; i < scene.meshes.size(); ++i)
    a.push_back({mesh_component(static_cast<int>(i)), "spring k_m w w^T along the line of action, between rigid bodies",
                 split ? "the same spring between the two bodies' mesh nodes (at the teeth)" : "the same spring between the two reference nodes",
                 false, ""});
  a.push_back({engine_and_load_component(), "inertias on torsional springs", "the same inertias and springs", false, ""});
  note_effective_factors(scene, a);
  return a;
}

namespace {

/// dᵀKd of the unit relative deformations of two nodes (12 coordinates, node A then B).
std::array<double, 4> directional(const Eigen::MatrixXd& k) {
  const auto energy = [&](int component) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(12);
    d(component) = -0.5;
    d(6 + component) = 0.5;
    return d.dot(k * d);
  };
  return {{energy(0), energy(3), 0.5 * (energy(1) + energy(2)), 0.5 * (energy(4) + energy(5))}};
}

/// The lumped Timoshenko shaft's stiffness between its end nodes: its elements assembled and
/// the inner nodes condensed out.
Eigen::MatrixXd lumped_shaft_stiffness(const lumped::Shaft& s) {
  const int n = 6 * (s.elements + 1);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  const Eigen::Matrix<double, 12, 12> element = lumped::timoshenko_stiffness(s.section, s.length / s.elements);
  for (int e = 0; e < s.elements; ++e) k.block<12, 12>(6 * e, 6 * e) += element;
  std::vector<int> ends;
  for (int c = 0; c < n; ++c)
    if (c < 6 || c >= n - 6) ends.push_back(c);
  return lumped::condense(k, ends);
}

}  // namespace

std::vector<StiffnessComparison> shaft_stiffness(const lumped::GearTrain& train, const Eigen::MatrixXd& condensed,
                                                 const std::vector<lumped::Coordinate>& coordinates) {
  std::vector<StiffnessComparison> out;
  if (condensed.rows() != static_cast<Eigen::Index>(coordinates.size())) return out;
  std::map<std::string, int> index;
  for (std::size_t r = 0; r < coordinates.size(); ++r) index[coordinates[r].label] = static_cast<int>(r);
  const char* const components[6] = {"u_x", "u_y", "u_z", "theta_x", "theta_y", "theta_z"};
  const Direction directions[4] = {Direction::axial, Direction::torsion, Direction::bending, Direction::tilt};
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    const auto& s = train.shafts[i];
    std::vector<int> rows;
    for (const auto* body : {&train.bodies[2 * i + 1], &train.bodies[2 * i + 2]})
      for (const char* c : components) {
        const auto it = index.find(body->name + "." + c);
        if (it != index.end()) rows.push_back(it->second);
      }
    if (rows.size() != 12) continue;
    Eigen::MatrixXd fe(12, 12);
    for (int a = 0; a < 12; ++a)
      for (int b = 0; b < 12; ++b) fe(a, b) = condensed(rows[static_cast<std::size_t>(a)], rows[static_cast<std::size_t>(b)]);
    const auto fe_k = directional(fe);
    std::array<std::optional<double>, 4> lumped_k;
    if (s.model == lumped::ShaftModel::rigid) {
      lumped_k = {{s.section.axial_rigidity() / s.length,
                   s.section.torsional_rigidity() / s.length, std::nullopt, std::nullopt}};
    } else {
      const auto k = directional(lumped_shaft_stiffness(s));
      lumped_k = {{k[0], k[1], k[2], k[3]}};
    }
    for (int d = 0; d < 4; ++d)
      out.push_back({countershaft_component(static_cast<int>(i)), directions[d], lumped_k[d], fe_k[d],
                     lumped_k[d] ? fe_k[d] / *lumped_k[d] : 0.0});
  }
  return out;
}

namespace {

const Direction kBearingDirection[6] = {Direction::axial, Direction::radial, Direction::radial, Direction::axial, Direction::tilt,
                                        Direction::tilt};

}  // namespace

std::vector<EnergyShare> strain_energy_shares(const lumped::GearTrain& train, const lumped::System& system,
                                              const lumped::ModalResult& modes, int mode) {
  const Eigen::VectorXd u = lumped::expand(system, modes.shapes.col(mode));
  // (component, direction) → energy, ordered by their names (the order of equal shares below)
  std::map<std::pair<std::string, std::string>, double> energy;
  std::map<std::pair<std::string, std::string>, std::pair<Component, Direction>> typed;
  const auto add = [&](const Component& c, Direction d, double e) {
    const std::pair<std::string, std::string> key{c.name, to_string(d)};
    energy[key] += e;
    typed.emplace(key, std::make_pair(c, d));
  };
  // Bearings.
  for (std::size_t b = 0; b < train.bodies.size(); ++b) {
    const auto& body = train.bodies[b];
    const int o = system.body_offset[b];
    const double k[6] = {body.bearing.x, body.bearing.y, body.bearing.z, 0.0, body.bearing.tilt[0], body.bearing.tilt[1]};
    for (int c = 0; c < 6; ++c)
      if (k[c] != 0.0)
        add(body_component(Component::Kind::bearings_of_body, static_cast<int>(b), body.name), kBearingDirection[c], k[c] * u(o + c) * u(o + c));
  }
  // Meshes.
  const Eigen::MatrixXd delta = lumped::mesh_deflections(system, u);
  for (int i = 0; i < train.n_meshes(); ++i)
    add(mesh_component(i), Direction::line_of_action, system.mesh_stiffness[static_cast<std::size_t>(i)] * delta(i, 0) * delta(i, 0));
  // Engine and load couplings.
  const double de = u(system.engine_index) - u(system.body_offset.front() + 3);
  const double dl = u(system.load_index) - u(system.body_offset.back() + 3);
  add(engine_and_load_component(), Direction::torsion, train.engine.stiffness * de * de + train.load.stiffness * dl * dl);
  // Counter-shafts, element by element on their nodes' full coordinates.
  std::map<std::string, int> row_of;
  for (int r = 0; r < system.n_full_dofs(); ++r) row_of[system.full_coordinates[static_cast<std::size_t>(r)].label] = r;
  for (std::size_t i = 0; i < train.shafts.size(); ++i) {
    const auto& s = train.shafts[i];
    const Component shaft = countershaft_component(static_cast<int>(i));
    const std::string& name = shaft.name;
    std::vector<int> nodes{system.body_offset[2 * i + 1]};
    for (int k = 1; s.model == lumped::ShaftModel::timoshenko && k < s.elements; ++k)
      nodes.push_back(row_of.at(name + ".node" + std::to_string(k) + ".u_x"));
    nodes.push_back(system.body_offset[2 * i + 2]);
    if (s.model == lumped::ShaftModel::rigid) {
      const double axial = s.section.axial_rigidity() / s.length;
      const double torsion = s.section.torsional_rigidity() / s.length;
      const double dx = u(nodes[1]) - u(nodes[0]), dt = u(nodes[1] + 3) - u(nodes[0] + 3);
      add(shaft, Direction::axial, axial * dx * dx);
      add(shaft, Direction::torsion, torsion * dt * dt);
      continue;
    }
    const Eigen::Matrix<double, 12, 12> k = lumped::timoshenko_stiffness(s.section, s.length / s.elements);
    for (std::size_t e = 0; e + 1 < nodes.size(); ++e) {
      Eigen::Matrix<double, 12, 1> ue;
      ue << u.segment<6>(nodes[e]), u.segment<6>(nodes[e + 1]);
      // The straight element's stiffness does not couple axial, torsion and the two bending planes.
      const auto part = [&](std::initializer_list<int> local) {
        Eigen::Matrix<double, 12, 1> v = Eigen::Matrix<double, 12, 1>::Zero();
        for (int c : local) v(c) = ue(c), v(c + 6) = ue(c + 6);
        return v.dot(k * v);
      };
      add(shaft, Direction::axial, part({0}));
      add(shaft, Direction::torsion, part({3}));
      add(shaft, Direction::bending, part({1, 5}) + part({2, 4}));
    }
  }
  const double total = modes.eigenvalues(mode);
  std::vector<EnergyShare> out;
  for (const auto& [key, e] : energy)
    if (e > 0.0) out.push_back({typed.at(key).first, typed.at(key).second, total > 0.0 ? e / total : 0.0});
  std::sort(out.begin(), out.end(), [](const EnergyShare& a, const EnergyShare& b) { return a.share > b.share; });
  return out;
}

}  // namespace gearvib::studies
