#pragma once
/// \file
/// Writing FE results: JSON (frequencies, fitted body motions, health, cost), a text table, and
/// VTU files of the mode shapes for ParaView (deal.II DataOut).
#include <array>
#include <string>
#include <vector>

#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/shape_svg.hpp"

namespace gearvib::io {

/// What a report says about where the results came from.
struct FemReport {
  std::string title, scene, mesh;
  const fem::Solution* solution = nullptr;
};

/// JSON: `dofs`, `fe_dofs`, `frequencies_hz`, `eigenvalues_rad2_per_s2`, `rigid_body_modes`,
/// `max_residual`, `orthogonality_error`, `coordinates` (labels) and `fitted_shapes` (one array
/// per mode in that order), `bodies` (group name and mass), `stages` (seconds and memory).
std::string fem_json(const FemReport& report);

/// CSV, one row per mode (rigid-body modes counted): `mode`, `frequency_hz`, `digits` (empty for
/// a rigid-body mode), `rigid` (0/1), `least_rigid_body` and `least_rigidity` (the gear body
/// whose fitted rigid motion carries the least of its kinetic energy, and that share; empty
/// without fitted bodies).
std::string fem_csv(const FemReport& report);

/// A text table: one line per mode with its frequency and the largest fitted coordinates
/// (rotations as arc lengths r·θ with r the body's radius), or every fitted coordinate when
/// `all_coordinates`.
std::string fem_table(const FemReport& report, const std::vector<double>& body_radius,
                      bool all_coordinates);

/// The mode shapes (vector fields `mode_01`, …) and the body of each cell, as one VTU file,
/// through a temporary file and a rename. Refuses to overwrite any of `inputs`. A `path` ending in
/// .pvtu is a ParaView record of pieces beside it, FILE_R.vtu, one per process that holds cells:
/// under mpirun with SolveOptions::field_pieces each rank writes its own (each cell of the mesh is
/// in one piece), else the whole mesh is the one piece FILE_0.vtu.
void write_vtu(const fem::Solution& solution, const std::string& path,
               const std::vector<std::string>& inputs);
/// Whether write_vtu() writes `path` as a .pvtu record and its pieces.
bool is_pvtu_path(const std::string& path);
/// Checks `path` for write_vtu() as check_output_path() does, and for a .pvtu the files of its
/// pieces on `processes` processes too.
void check_vtu_path(const std::string& path, const std::vector<std::string>& inputs, int processes);
/// The flexible mode shapes as a series for ParaView (io::write_mode_series()): `pvd_path` and
/// one VTU per mode beside it, each with its shape as the vector field `displacement`.
void write_vtu_series(const fem::Solution& solution, const std::string& pvd_path, const std::vector<std::string>& inputs);

/// Where the FE picture of a mode samples the solid: the outline of `train`'s bodies
/// (io::train_outline()) with every point moved to the solid's node nearest it among the nodes of
/// that body's own group (`pinion_1`, `countershaft_1`, …), and the displacement coordinates of
/// each such node. A body whose group the mesh lacks has no wires.
struct FemOutline {
  std::vector<Wire> wires;  ///< at the nodes, no displacement yet
  std::vector<std::vector<std::array<long long, 3>>> dofs;  ///< per wire and point
};
FemOutline fem_outline(const fem::Solution& solution, const lumped::GearTrain& train);
/// The wires of `outline` displaced by mode `mode` (0-based, rigid-body modes counted, as
/// Solution::frequencies_hz), scaled by `sign`.
std::vector<Wire> fem_mode_wires(const fem::Solution& solution, const FemOutline& outline, int mode, double sign = 1.0);

}  // namespace gearvib::io
