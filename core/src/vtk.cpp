#include "gearvib/core/vtk.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "gearvib/core/error.hpp"
#include "gearvib/core/output.hpp"

#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

std::string mode_name(int mode) { return format("mode_%02.0f", mode + 1.0); }

std::string vtu_text(const VtuGrid& g) {
  constexpr int kHexahedron = 12, kWedge = 13;
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<UnstructuredGrid>\n";
  if (!g.fields.empty()) {
    s << "<FieldData>\n";
    for (const auto& [name, values] : g.fields) {
      s << "<DataArray type=\"Float64\" Name=\"" << xml_escape(name) << "\" NumberOfTuples=\"" << values.size()
        << "\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < values.size(); ++i) s << format_number(values[i]) << (i + 1 < values.size() ? " " : "\n");
      s << "</DataArray>\n";
    }
    s << "</FieldData>\n";
  }
  s << "<Piece NumberOfPoints=\"" << g.points.size() << "\" NumberOfCells=\"" << g.cells.size() << "\">\n";
  const auto vectors = [&](const std::vector<std::array<double, 3>>& v) {
    for (const auto& p : v) s << format_number(p[0]) << ' ' << format_number(p[1]) << ' ' << format_number(p[2]) << '\n';
  };
  s << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  vectors(g.points);
  s << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& c : g.cells) {
    if (c.size() != 8 && c.size() != 6) throw std::invalid_argument("vtu_text: a cell of " + std::to_string(c.size()) + " points");
    for (std::size_t k = 0; k < c.size(); ++k) s << c[k] << (k + 1 < c.size() ? " " : "\n");
  }
  s << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  std::size_t offset = 0;
  for (const auto& c : g.cells) s << (offset += c.size()) << '\n';
  s << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (const auto& c : g.cells) s << (c.size() == 8 ? kHexahedron : kWedge) << '\n';
  s << "</DataArray>\n</Cells>\n";
  if (!g.vectors.empty()) {
    s << "<PointData Vectors=\"" << xml_escape(g.vectors.front().first) << "\">\n";
    for (const auto& [name, v] : g.vectors) {
      if (v.size() != g.points.size()) throw std::invalid_argument("vtu_text: '" + name + "' has another length than the points");
      s << "<DataArray type=\"Float64\" Name=\"" << xml_escape(name) << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      vectors(v);
      s << "</DataArray>\n";
    }
    s << "</PointData>\n";
  }
  if (!g.cell_body.empty()) {
    s << "<CellData Scalars=\"body\">\n<DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n";
    for (int b : g.cell_body) s << b << '\n';
    s << "</DataArray>\n</CellData>\n";
  }
  s << "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return s.str();
}

std::string pvd_text(const std::vector<std::pair<double, std::string>>& steps) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [time, file] : steps)
    s << "<DataSet timestep=\"" << format_number(time) << "\" group=\"\" part=\"0\" file=\"" << xml_escape(file) << "\"/>\n";
  s << "</Collection>\n</VTKFile>\n";
  return s.str();
}

void check_mode_series_path(const std::string& pvd_path, const std::vector<std::string>& inputs) {
  if (std::filesystem::path(pvd_path).extension() != ".pvd")
    throw InputError(pvd_path + ": a mode series is a .pvd file (its .vtu files are written beside it)");
  check_output_path(pvd_path, inputs);
}

void write_mode_series(const std::string& pvd_path, const std::vector<int>& modes,
                       const std::function<std::string(int)>& vtu_of, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  check_mode_series_path(pvd_path, inputs);
  const fs::path pvd(pvd_path);
  std::vector<std::pair<double, std::string>> steps;
  std::vector<std::string> paths;
  for (const int m : modes) {
    const std::string name = pvd.stem().string() + "_" + mode_name(m) + ".vtu";
    steps.emplace_back(m + 1.0, name);
    paths.push_back((pvd.parent_path() / name).string());
  }
  for (const std::string& path : paths) check_output_path(path, inputs);
  for (std::size_t k = 0; k < modes.size(); ++k) write_output(paths[k], vtu_of(modes[k]), inputs);
  write_output(pvd_path, pvd_text(steps), inputs);
}

}  // namespace gearvib::io
