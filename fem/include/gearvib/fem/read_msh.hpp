#pragma once
/// \file
/// Reading Gmsh mesh files. The reader is our own (not deal.II's GridIn): it checks the header
/// (ASCII only), the physical names, element types and orientation, and names the file and
/// line in every error (deal.II's GridIn checks the header only in debug builds: docs/fem.md).
#include <string>
#include <string_view>

#include "gearvib/fem/mesh_data.hpp"

namespace gearvib::io {

/// Reads an ASCII Gmsh file, MSH 4.1 or 2.2: the tetrahedra (4- or 10-node; only the corner
/// nodes are used) of every physical volume, which must have a name. Lower-dimensional
/// elements are skipped. Throws io::InputError for a binary or other-version file, a truncated
/// or malformed section, a volume element that is not a tetrahedron, a volume in no or in two
/// physical groups, an unnamed physical volume, an empty mesh, or inverted cells.
fem::MeshData read_msh(const std::string& path);

/// As read_msh(), from the text of a file; `source_name` stands for the file in messages.
fem::MeshData parse_msh(std::string_view text, const std::string& source_name);

}  // namespace gearvib::io
