#pragma once
// Shared helpers of the FE tests: meshes of simple solids and Timoshenko beam references.
#include <string>

#include <Eigen/Core>

#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::test {

inline lumped::Material steel() { return {2.06e11, 0.3, 7850.0}; }

/// A solid cylinder along +X from x = 0, meshed by Gmsh (one group "body").
inline fem::MeshData cylinder_mesh(double length, double radius, double h, int curvature = 24) {
  fem::Layout layout;
  fem::Cylinder c;
  c.group = "body";
  c.start = Eigen::Vector3d::Zero();
  c.length = length;
  c.outer_radius = radius;
  c.material = steel();
  layout.bodies.push_back(c);
  fem::MeshOptions o;
  o.element_size = h;
  o.curvature_elements = curvature;
  return fem::generate_mesh(layout, o);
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

/// Bending frequencies (Hz) of a uniform Timoshenko beam of a solid circular section, by a chain
/// of `elements` Przemieniecki elements in one plane with lumped translational and rotary mass
/// (converged to ~1e-5 at 400 elements); `clamped` fixes the end x = 0, else both ends are free.
Eigen::VectorXd timoshenko_bending_hz(double length, double radius, const lumped::Material& m,
                                      bool clamped, int elements = 400);

}  // namespace gearvib::test
