#pragma once
/// \file
/// The 3-D FE model: elastic tetrahedra (deal.II, FE_SimplexP of order 1 or 2) for every body,
/// a reference node of 6 coordinates per gear body tied rigidly (RBE2-type, as
/// AffineConstraints) to a surface of that body, and the lumped model's own springs between
/// those reference nodes (meshes k_m w wᵀ, bearings, engine and load with their inertias).
/// The problem (problem.hpp), what a solve is asked for (solve_options.hpp) and what it gives
/// (solution.hpp); solve() runs the stages docs/fem.md describes. deal.II stays inside the .cpp
/// files: these headers need Eigen only.
#include <functional>
#include <string>

#include "gearvib/fem/problem.hpp"
#include "gearvib/fem/solution.hpp"
#include "gearvib/fem/solve_options.hpp"

namespace gearvib::fem {

/// Assembles and solves the lowest modes of the problem (after SolveOptions::validate() and
/// check_problem(); the coupling geometry is checked before any assembly, io::InputError). Free
/// bodies make K singular, so the pencil is shifted by σ < 0 and factored once (CHOLMOD on one
/// process, MUMPS for SLEPc and under mpirun; a dense LDLT for a small problem); the eigensolver
/// of SolveOptions runs on that factor, and the accuracy bounds and the condensation use it too
/// (docs/fem.md). Numerical trouble (factorization, convergence, residuals) is a status and
/// message, not an exception.
Solution solve(const Problem& problem, const SolveOptions& options);

/// A scene's FE modes and where its mesh came from (mesh_description()).
struct SceneSolution {
  Solution solution;
  std::string mesh_name;
};
/// mesh_scene() and solve(): the run of `gearvib fem` and of the Python module's fem(), with
/// the mesh stage first in the solution's costs and `options.progress` for both. `warn` receives
/// each of MeshedScene::warnings once the mesh is made, before the solve.
SceneSolution solve_scene(const lumped::Scene& scene, const std::string& scene_source, const SolveOptions& options,
                          const std::function<void(const std::string&)>& warn);

}  // namespace gearvib::fem
