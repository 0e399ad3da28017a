#pragma once
// Under mpirun, the mode fields as one piece of the mesh per rank (private header): each rank
// keeps the cells it integrated in the fit (each cell of the mesh in one piece), connected, with
// the modes on them (fit_rigid_motions(), body_fit.cpp), and writes them as its piece of a .pvtu
// (write_vtu(), write_fem.cpp). docs/fem.md describes the files.
#include <memory>
#include <string>

#include "discretisation.hpp"

namespace gearvib::fem {

/// On a worker rank: its piece of the last solve's mode fields (null: none, or no cells). Not
/// collective.
std::unique_ptr<Discretisation>& kept_piece();
/// The file of rank r's piece of the .pvtu at `pvtu_path`: its path without ".pvtu", "_r.vtu".
std::string piece_path(const std::string& pvtu_path, int r);
/// On a worker rank: its part of rank 0's write_vtu() of a .pvtu (write_fem.cpp).
void write_piece_on_this_rank();

}  // namespace gearvib::fem
