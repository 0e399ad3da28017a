#pragma once
// The FE subcommands (gearvib fem, gearvib mesh), in their own program gearvib-fem so that the
// lumped commands never load deal.II or Gmsh; `gearvib fem …` runs `gearvib-fem fem …`.
#include <string>

#include <CLI/CLI.hpp>

namespace gearvib::app {

/// Options of `gearvib fem`: each flag, when given, overrides the scene's [fem] key.
struct FemOptions {
  std::string scene, mesh;
  int modes = 0, order = 0;
  double element_size = 0.0, shift = 0.0;
  std::string coupling;
  std::string json, vtu, write_mesh;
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
  bool verbose = false;
};
void add_mesh_command(CLI::App& app, MeshCommandOptions& options);
int run_mesh(const MeshCommandOptions& options);

}  // namespace gearvib::app
