#pragma once
// Shared helpers of the FE tests: meshes of simple solids and Timoshenko beam references.
#include <string>

#include <Eigen/Core>

#include "gearvib/core/format.hpp"
#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::test {

inline lumped::Material steel() { return {2.06e11, 0.3, 7850.0}; }

/// A tube (a solid cylinder when inner = 0) along +X from x = 0, meshed by Gmsh (one group
/// "body"): tet4, or curved tet10 with order 2 (straight-sided tet10 with `straight`).
inline fem::MeshData tube_mesh(double length, double outer, double inner, double h, int curvature, int order = 1,
                               bool straight = false) {
  fem::Layout layout;
  fem::Cylinder c;
  c.group = "body";
  c.start = Eigen::Vector3d::Zero();
  c.length = length;
  c.outer_radius = outer;
  c.inner_radius = inner;
  c.material = steel();
  layout.bodies.push_back(c);
  fem::MeshOptions o;
  o.element_size = h;
  o.curvature_elements = curvature;
  o.order = order;
  o.straight_edges = straight;
  return fem::generate_mesh(layout, o);
}

/// A solid cylinder along +X from x = 0, meshed by Gmsh in tet4 (one group "body").
inline fem::MeshData cylinder_mesh(double length, double radius, double h, int curvature = 24) {
  return tube_mesh(length, radius, 0.0, h, curvature);
}

/// A free elastic problem of one material.
inline fem::Problem free_problem(fem::MeshData mesh, int order, double estimate_hz) {
  fem::Problem p;
  p.materials.assign(mesh.groups.size(), steel());
  p.order = order;
  p.expected_rigid = 6 * fem::n_connected_pieces(mesh);
  p.frequency_estimate_hz = estimate_hz;
  p.mesh = std::move(mesh);
  return p;
}

/// A very stiff helical pair (E = 2.06e15 Pa) as scene text: the FE model is then the lumped one,
/// so compare passes; `gear_modulus` changes only the FE gear (the lumped gear body is rigid
/// whatever its material), so a soft one makes compare fail.
inline std::string stiff_pair_scene(double gear_modulus) {
  return "[material]\nyoungs_modulus = 2.06e15\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[engine]\ninertia = 0.05\ntorsional_stiffness = 2.0e3\n[load]\ninertia = 0.2\ntorsional_stiffness = 2.0e3\n"
         "[fem]\norder = 1\nelement_size = 0.012\ncurvature_elements = 24\nmodes = 14\n"
         "[[mesh]]\nrotation = \"cw\"\npressure_angle = 20.0\nhelix_angle = 15.0\nstiffness = 4.0e8\n"
         "  [mesh.pinion]\n  teeth = 30\n  pitch_radius = 0.045\n  face_width = 0.02\n"
         "  bearing = { x = 1.0e8, y = 5.0e8, z = 3.0e8, tilt = [2.0e5, 3.0e5] }\n"
         "  [mesh.gear]\n  teeth = 45\n  pitch_radius = 0.0675\n  face_width = 0.02\n  bore_radius = 0.015\n"
         "  material = { youngs_modulus = " + io::format_number(gear_modulus) + ", poisson_ratio = 0.3, density = 7850.0 }\n"
         "  bearing = { x = 2.0e8, y = 4.0e8, z = 6.0e8, tilt = [5.0e5, 1.0e5] }\n";
}

/// Bending frequencies (Hz) of a uniform Timoshenko beam of a solid circular section, by a chain
/// of `elements` Przemieniecki elements in one plane with lumped translational and rotary mass
/// (converged to ~1e-5 at 400 elements); `clamped` fixes the end x = 0, else both ends are free.
Eigen::VectorXd timoshenko_bending_hz(double length, double radius, const lumped::Material& m,
                                      bool clamped, int elements = 400);

}  // namespace gearvib::test
