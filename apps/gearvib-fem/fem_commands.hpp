#pragma once
// The FE subcommands (gearvib fem, gearvib mesh), in their own program gearvib-fem so that the
// lumped commands never load deal.II or Gmsh; `gearvib fem …` runs `gearvib-fem fem …`.
#include <string>

#include <CLI/CLI.hpp>

#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::app {

/// The FE flags that fem, compare and convergence share (fem::FemOverrides); each, when given,
/// overrides the scene's [fem] key.
using fem::FemOverrides;
/// Registers --mesh, --modes (described by `modes_help`, default fem's), --order,
/// --element-size, --shaft-ends, --coupling, --geometry, --corner-refinement on `cmd`.
void add_fem_overrides(CLI::App* cmd, FemOverrides& o, const std::string& modes_help = "");
/// Registers --corner-refinement ([fem] corner_refinement) on `cmd`, into `value` (0: not given).
void add_corner_refinement_option(CLI::App* cmd, double& value);
using fem::apply_fem_overrides;
/// Options of `gearvib fem`.
struct FemOptions {
  std::string scene;
  FemOverrides fe;
  double shift = 0.0;
  std::string eigensolver;
  int block_size = 0;
  std::string json, csv, vtu, pvd, write_mesh;
  bool shapes = false, quiet = false;
};
void add_fem_command(CLI::App& app, FemOptions& options);
int run_fem(const FemOptions& options);

/// Options of `gearvib mesh`.
struct MeshCommandOptions {
  std::string scene, output;
  int order = 1;
  double element_size = 0.0;
  int curvature_elements = 0;
  double corner_refinement = 0.0;
  bool straight = false, verbose = false, quiet = false;
};
void add_mesh_command(CLI::App& app, MeshCommandOptions& options);
int run_mesh(const MeshCommandOptions& options);

}  // namespace gearvib::app
