#pragma once
/// \file
/// VTK XML files that ParaView opens: an unstructured grid of hexahedra and wedges with vector
/// point data (ASCII .vtu), and a collection of such files as one time series (.pvd).

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace gearvib::io {

/// Points, cells and their data, written by vtu_text().
struct VtuGrid {
  std::vector<std::array<double, 3>> points;
  /// Each cell's point indices: 8 a hexahedron (VTK order: one face whose right-hand normal
  /// points to the opposite face, then that face), 6 a wedge (one triangle whose right-hand normal
  /// points away from the opposite one, then that one).
  std::vector<std::vector<long long>> cells;
  std::vector<int> cell_body;  ///< per cell: the body it belongs to (cell data "body")
  /// Vector point data: (name, one vector per point).
  std::vector<std::pair<std::string, std::vector<std::array<double, 3>>>> vectors;
  /// Field data: (name, values), e.g. each mode's frequency.
  std::vector<std::pair<std::string, std::vector<double>>> fields;
};

/// `mode_NN`, the name of mode `mode` (0-based, rigid-body modes counted; NN numbers it from 1,
/// as the tables do) in every VTU field and file name: the FE's and the lumped model's files
/// name a mode alike, so that ParaView shows them side by side.
std::string mode_name(int mode);

/// The grid as an ASCII VTK XML UnstructuredGrid (.vtu), every number in shortest round-trip form.
std::string vtu_text(const VtuGrid& grid);

/// A ParaView collection (.pvd): `steps` (time, file) in order, each file a path relative to the
/// .pvd's folder. ParaView's time control then steps through the files.
std::string pvd_text(const std::vector<std::pair<double, std::string>>& steps);

/// Throws InputError when `pvd_path` cannot take a mode series (write_mode_series()): not a
/// .pvd file, or refused by check_output_path(). Long runs call it before they start.
void check_mode_series_path(const std::string& pvd_path, const std::vector<std::string>& inputs);
/// A mode series beside `pvd_path` (FOLDER/NAME.pvd): FOLDER/NAME_mode_NN.vtu for every mode of
/// `modes` (0-based, rigid-body modes counted; NN numbers it from 1, as the tables do), its text
/// from `vtu_of`(mode), then the .pvd listing them with the mode number as the time, so that
/// ParaView's time control steps from mode to mode. Throws InputError for a path that does not
/// end in .pvd, and as write_output() does; nothing is written when a path is refused.
void write_mode_series(const std::string& pvd_path, const std::vector<int>& modes,
                       const std::function<std::string(int)>& vtu_of, const std::vector<std::string>& inputs);

}  // namespace gearvib::io
