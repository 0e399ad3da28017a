#include "gearvib/fem/write_fem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>

#include <deal.II/numerics/data_out.h>
#include <nlohmann/json.hpp>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/core/vtk.hpp"
#include "gearvib/fem/layout.hpp"
#include "discretisation.hpp"
#include "field_pieces.hpp"
#include "mpi_messages.hpp"
#include "mpi_runtime.hpp"

namespace gearvib::io {

std::string fem_json(const FemReport& report) {
  const fem::Solution& s = *report.solution;
  nlohmann::ordered_json j;
  j["title"] = report.title;
  j["scene"] = report.scene;
  j["mesh"] = report.mesh;
  j["status"] = gearvib::to_string(s.status);
  j["message"] = s.message;
  j["element_order"] = s.order;
  j["geometry"] = s.curved ? "curved" : "straight";
  j["cells"] = s.n_cells;
  j["nodes"] = s.n_nodes;
  j["fe_dofs"] = s.n_fe_dofs;
  j["constrained_dofs"] = s.n_constrained;
  j["dofs"] = s.n_dofs;
  j["solver"] = s.solver;
  j["ranks"] = s.ranks;
  if (s.factor_entries > 0.0) j["factor_entries"] = s.factor_entries;
  if (!s.rows_per_rank.empty()) {
    j["rows_per_rank"] = s.rows_per_rank;
    j["cells_per_rank"] = s.cells_per_rank;
    j["cells_on_two_or_more_ranks"] = s.cells_on_several_ranks;
  }
  if (!s.peak_rss_mb_per_rank.empty()) j["peak_rss_mb_per_rank"] = s.peak_rss_mb_per_rank;
  j["shift_rad2_per_s2"] = s.shift;
  j["flexible_modes_asked"] = s.n_asked;
  j["modes_requested"] = s.n_requested;
  j["modes_converged"] = s.n_converged;
  j["operator_applications"] = s.n_operator_applications;
  j["rigid_body_modes"] = s.n_rigid;
  j["expected_rigid_body_modes"] = s.expected_rigid;
  j["rigid_body_modes_deflated"] = s.rigid_deflated;
  j["rigid_body_residual"] = s.rigid_residual;
  j["max_residual"] = s.max_residual;
  j["orthogonality_error"] = s.orthogonality;
  j["min_digits"] = s.min_digits;
  j["frequencies_hz"] = std::vector<double>(s.frequencies_hz.data(), s.frequencies_hz.data() + s.frequencies_hz.size());
  j["digits"] = std::vector<double>(s.digits.data(), s.digits.data() + s.digits.size());
  j["eigenvalues_rad2_per_s2"] = std::vector<double>(s.eigenvalues.data(), s.eigenvalues.data() + s.eigenvalues.size());
  j["eigenvalue_bounds_rad2_per_s2"] = std::vector<double>(s.eigenvalue_bounds.data(), s.eigenvalue_bounds.data() + s.eigenvalue_bounds.size());
  auto labels = nlohmann::ordered_json::array();
  for (const auto& c : s.coordinates) labels.push_back(c.label);
  j["coordinates"] = labels;
  auto shapes = nlohmann::ordered_json::array();
  for (int m = 0; m < s.fitted.cols(); ++m) {
    std::vector<double> column(s.fitted.rows());
    for (int r = 0; r < s.fitted.rows(); ++r) column[r] = s.fitted(r, m);
    shapes.push_back(column);
  }
  j["fitted_shapes"] = shapes;
  auto bodies = nlohmann::ordered_json::array();
  for (std::size_t g = 0; g < s.group_names.size(); ++g)
    bodies.push_back({{"name", s.group_names[g]}, {"mass_kg", s.body_mass[g]}});
  j["bodies"] = bodies;
  const auto rows = [](const Eigen::MatrixXd& m) {
    auto out = nlohmann::ordered_json::array();
    for (int c = 0; c < m.cols(); ++c) {
      std::vector<double> column(static_cast<std::size_t>(m.rows()));
      for (int r = 0; r < m.rows(); ++r) column[static_cast<std::size_t>(r)] = m(r, c);
      out.push_back(column);
    }
    return out;
  };
  j["energy_share"] = rows(s.group_energy);      // per mode, per body of `bodies`
  j["body_rigidity"] = rows(s.body_rigidity);    // per mode, per gear body (order of coordinates)
  auto stages = nlohmann::ordered_json::array();
  for (const auto& c : s.costs)
    stages.push_back({{"stage", c.stage}, {"seconds", c.seconds}, {"peak_rss_mb", c.peak_rss_mb}});
  j["stages"] = stages;
  return j.dump(1) + "\n";
}

std::string fem_csv(const FemReport& report) {
  const fem::Solution& s = *report.solution;
  Table t;
  t.header = {"mode", "frequency_hz", "digits", "rigid", "least_rigid_body", "least_rigidity"};
  const bool rigidity = s.body_rigidity.rows() > 0 && s.body_rigidity.cols() == s.n_modes();
  for (int m = 0; m < s.n_modes(); ++m) {
    std::string body, least;
    if (rigidity) {
      Eigen::Index b = 0;
      least = format_number(s.body_rigidity.col(m).minCoeff(&b));
      if (static_cast<std::size_t>(b) < s.reference_group.size())
        body = s.group_names[static_cast<std::size_t>(s.reference_group[static_cast<std::size_t>(b)])];
    }
    t.rows.push_back({std::to_string(m + 1), format_number(s.frequencies_hz(m)),
                      m >= s.n_rigid && m < s.digits.size() ? format("%.1f", s.digits(m)) : std::string(),
                      m < s.n_rigid ? "1" : "0", body, least});
  }
  return t.csv();
}

std::string fem_table(const FemReport& report, const std::vector<double>& body_radius,
                      bool all_coordinates) {
  const fem::Solution& s = *report.solution;
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%s: FE model, P%d%s, %d cells, %d coordinates solved (%d FE, %d tied)\n",
                report.scene.c_str(), s.order, s.curved ? " curved" : "", s.n_cells, s.n_dofs, s.n_fe_dofs, s.n_constrained);
  out << line;
  std::snprintf(line, sizeof line, "rigid-body modes: %d   max residual: %.1e   orthogonality: %.1e   status: %s\n",
                s.n_rigid, s.max_residual, s.orthogonality, gearvib::to_string(s.status));
  out << line;
  // Arc-length scale of each fitted row: r for rotations of body b, 1 otherwise.
  std::vector<double> scale(s.coordinates.size(), 1.0);
  for (std::size_t r = 0; r < s.coordinates.size(); ++r) {
    const std::string& label = s.coordinates[r].label;
    if (label.find(".theta_") == std::string::npos || label.rfind("engine", 0) == 0 || label.rfind("load", 0) == 0) continue;
    // bodies are numbered pinion1, gear1, pinion2, …: body index from the label
    const bool pinion = label.rfind("pinion", 0) == 0;
    const int number = std::atoi(label.c_str() + (pinion ? 6 : 4));
    const int b = 2 * (number - 1) + (pinion ? 0 : 1);
    if (b >= 0 && b < static_cast<int>(body_radius.size())) scale[r] = body_radius[b];
  }
  const bool fitted = !s.coordinates.empty();
  // The least rigid gear body of each mode: a fitted motion that looks rigid can hide a disc mode.
  const bool rigidity = s.body_rigidity.rows() > 0 && s.body_rigidity.cols() == s.n_modes();
  out << (fitted ? " mode  frequency (Hz)  digits" + std::string(rigidity ? "  least rigid body    " : "") +
                       "  largest fitted coordinates (rotations as r*theta)\n"
                 : std::string(" mode  frequency (Hz)  digits\n"));
  for (int m = 0; m < s.n_modes(); ++m) {
    std::snprintf(line, sizeof line, "%5d  %14.6g  %6s ", m + 1, s.frequencies_hz(m),
                  m < s.n_rigid ? "rigid" : m < s.digits.size() ? format("%.1f", s.digits(m)).c_str() : "");
    out << line;
    if (fitted && rigidity) {
      Eigen::Index b = 0;
      const double least = s.body_rigidity.col(m).minCoeff(&b);
      const std::string& name = static_cast<std::size_t>(b) < s.reference_group.size() ? s.group_names[static_cast<std::size_t>(s.reference_group[static_cast<std::size_t>(b)])] : "";
      std::snprintf(line, sizeof line, " %-9s %9.3g ", name.c_str(), least);
      out << line;
    }
    if (fitted) {
      std::vector<std::pair<double, int>> size;
      for (int r = 0; r < s.fitted.rows(); ++r) size.emplace_back(std::abs(s.fitted(r, m)) * scale[r], r);
      std::sort(size.rbegin(), size.rend());
      const double top = size.empty() ? 0.0 : size.front().first;
      for (std::size_t k = 0; k < std::min<std::size_t>(all_coordinates ? size.size() : 3, size.size()); ++k) {
        if (!all_coordinates && size[k].first < 0.1 * top) break;
        const int r = size[k].second;
        std::snprintf(line, sizeof line, "  %s %+.3f", s.coordinates[r].label.c_str(),
                      top > 0 ? s.fitted(r, m) * scale[r] / top : 0.0);
        out << line;
      }
    }
    out << "\n";
  }
  if (!s.message.empty()) out << "note: " << s.message << "\n";
  return out.str();
}

namespace {

/// The VTU of `modes` (indices into the discretisation's modes, each as the vector field of its
/// name) and the body of each cell, with each mode's frequency as field data (ParaView:
/// Information panel, spreadsheet "Field Data"): frequency_hz[k] belongs to the k-th field, 0 for
/// a rigid-body mode.
std::string modes_vtu(const fem::Discretisation& f, const std::vector<std::pair<std::size_t, std::string>>& modes) {
  dealii::DataOut<3> out;
  out.attach_dof_handler(f.dof_handler);
  const std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation> vector_field(
      3, dealii::DataComponentInterpretation::component_is_part_of_vector);
  for (const auto& [m, name] : modes)
    out.add_data_vector(f.modes[m], std::vector<std::string>(3, name), dealii::DataOut<3>::type_dof_data, vector_field);
  dealii::Vector<float> body(f.triangulation.n_active_cells());
  for (const auto& cell : f.triangulation.active_cell_iterators())
    body[cell->active_cell_index()] = static_cast<float>(cell->material_id());
  out.add_data_vector(body, "body");
  out.build_patches(f.mapping());
  std::ostringstream text;
  out.write_vtu(text);
  std::string vtu = text.str();
  std::ostringstream field;
  field << "<FieldData>\n<DataArray type=\"Float64\" Name=\"frequency_hz\" NumberOfTuples=\"" << modes.size()
        << "\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < modes.size(); ++k) {
    const auto m = static_cast<Eigen::Index>(modes[k].first);
    field << io::format("%.10g", m < f.frequencies_hz.size() ? f.frequencies_hz(m) : 0.0) << (k + 1 < modes.size() ? " " : "\n");
  }
  field << "</DataArray>\n</FieldData>\n";
  const std::string grid = "<UnstructuredGrid>";
  if (const auto at = vtu.find(grid); at != std::string::npos) vtu.insert(at + grid.size() + 1, field.str());
  return vtu;
}

/// Every mode of the fields, each as mode_NN.
std::vector<std::pair<std::size_t, std::string>> all_modes(const fem::Discretisation& f) {
  std::vector<std::pair<std::size_t, std::string>> modes;
  for (std::size_t m = 0; m < f.modes.size(); ++m) modes.emplace_back(m, mode_name(static_cast<int>(m)));
  return modes;
}

/// This process's piece of the .pvtu at `pvtu_path` (rank `rank`'s file); false, and no file,
/// for a piece without cells.
bool write_own_piece(const fem::Discretisation& f, const std::string& pvtu_path, int rank) {
  if (f.triangulation.n_active_cells() == 0) return false;
  write_output(fem::piece_path(pvtu_path, rank), modes_vtu(f, all_modes(f)), {});
  return true;
}

/// The .pvtu record of `pieces` (files beside it): the arrays of modes_vtu()'s pieces, `modes`
/// vectors mode_NN and the scalar body. Each piece carries the frequencies as its field data.
std::string pvtu_record(std::size_t modes, const std::vector<std::string>& pieces) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<PUnstructuredGrid GhostLevel=\"0\">\n<PPointData Scalars=\"body\">\n";
  for (std::size_t m = 0; m < modes; ++m)
    out << "<PDataArray type=\"Float32\" Name=\"" << mode_name(static_cast<int>(m)) << "\" NumberOfComponents=\"3\" format=\"binary\"/>\n";
  out << "<PDataArray type=\"Float32\" Name=\"body\" format=\"binary\"/>\n</PPointData>\n"
      << "<PPoints>\n<PDataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"binary\"/>\n</PPoints>\n";
  for (const std::string& piece : pieces) out << "<Piece Source=\"" << piece << "\"/>\n";
  out << "</PUnstructuredGrid>\n</VTKFile>\n";
  return out.str();
}

/// The fields as a .pvtu: one piece per process that holds cells (under mpirun each rank writes
/// its own, field_pieces.hpp; on one process the whole mesh is the one piece), then the record.
/// Every path is checked before any rank writes; a rank that fails still answers, and the first
/// failure is thrown after all have.
void write_pvtu(const fem::Discretisation& f, const std::string& path, const std::vector<std::string>& inputs) {
  check_vtu_path(path, inputs, f.pieces);
  if (f.pieces > 1) {
    fem::Command write;
    write.kind = fem::CommandKind::write_piece;
    fem::broadcast_command(write);
    fem::Pack message;
    message.array(std::vector<char>(path.begin(), path.end()));
    message.array(std::vector<double>(f.frequencies_hz.data(), f.frequencies_hz.data() + f.frequencies_hz.size()));
    for (int r = 1; r < f.pieces; ++r) fem::send_message(message, r, fem::kPiecePathTag, "the path of the mode fields' pieces");
  }
  std::string failure;
  std::vector<std::string> pieces;
  const auto file_name = [&](int r) { return std::filesystem::path(fem::piece_path(path, r)).filename().string(); };
  try {
    if (write_own_piece(f, path, 0)) pieces.push_back(file_name(0));
  } catch (const std::exception& e) {
    failure = e.what();
  }
  for (int r = 1; r < f.pieces; ++r) {
    fem::Unpack reply = fem::receive_message(r, fem::kPieceReplyTag);
    int status = 0;
    std::vector<char> what;
    reply.value(status);
    reply.array(what);
    if (status > 0) pieces.push_back(file_name(r));
    if (status < 0 && failure.empty()) failure = std::string(what.begin(), what.end());
  }
  if (!failure.empty()) throw InputError(failure);
  write_output(path, pvtu_record(f.modes.size(), pieces), inputs);
}

/// Fields in pieces serve a .pvtu alone.
void require_whole(const fem::Discretisation& f, const std::string& path) {
  if (f.pieces > 1)
    throw InputError(path + ": the mode fields are in one piece per MPI rank (SolveOptions::field_pieces), which only a .pvtu "
                     "writes: name the file FILE.pvtu");
}

}  // namespace

void write_vtu(const fem::Solution& solution, const std::string& path,
               const std::vector<std::string>& inputs) {
  if (!solution.fields) throw InputError(path + ": no mode shapes to write (the solve failed, or kept no mode fields: SolveOptions::keep_fields)");
  const fem::Discretisation& f = *solution.fields;
  if (is_pvtu_path(path)) return write_pvtu(f, path, inputs);
  require_whole(f, path);
  write_output(path, modes_vtu(f, all_modes(f)), inputs);
}

bool is_pvtu_path(const std::string& path) { return path.size() > 5 && path.compare(path.size() - 5, 5, ".pvtu") == 0; }

void check_vtu_path(const std::string& path, const std::vector<std::string>& inputs, int processes) {
  check_output_path(path, inputs);
  if (is_pvtu_path(path))
    for (int r = 0; r < processes; ++r) check_output_path(fem::piece_path(path, r), inputs);
}

void write_vtu_series(const fem::Solution& solution, const std::string& pvd_path, const std::vector<std::string>& inputs) {
  if (!solution.fields) throw InputError(pvd_path + ": no mode shapes to write (the solve failed, or kept no mode fields: SolveOptions::keep_fields)");
  const fem::Discretisation& f = *solution.fields;
  require_whole(f, pvd_path);
  std::vector<int> flexible;
  for (int m = solution.n_rigid; m < static_cast<int>(f.modes.size()); ++m) flexible.push_back(m);
  write_mode_series(pvd_path, flexible, [&](int m) { return modes_vtu(f, {{static_cast<std::size_t>(m), "displacement"}}); },
                    inputs);
}

FemOutline fem_outline(const fem::Solution& solution, const lumped::GearTrain& train) {
  FemOutline out;
  if (!solution.fields) return out;
  const fem::Discretisation& f = *solution.fields;
  require_whole(f, "the mode pictures");
  const auto& vertices = f.triangulation.get_vertices();
  // per vertex its 3 displacement coordinates, per group its vertices
  std::vector<std::array<long long, 3>> vertex_dofs(vertices.size(), {{-1, -1, -1}});
  std::vector<std::vector<unsigned>> group_vertices(solution.group_names.size());
  std::vector<char> seen(vertices.size() * solution.group_names.size(), 0);
  for (const auto& cell : f.dof_handler.active_cell_iterators())
    for (unsigned v = 0; v < cell->n_vertices(); ++v) {
      const unsigned node = cell->vertex_index(v);
      for (unsigned c = 0; c < 3; ++c) vertex_dofs[node][c] = static_cast<long long>(cell->vertex_dof_index(v, c));
      const std::size_t g = cell->material_id();
      if (g < group_vertices.size() && !seen[g * vertices.size() + node]) {
        seen[g * vertices.size() + node] = 1;
        group_vertices[g].push_back(node);
      }
    }
  std::vector<int> owner;
  const auto curves = train_outline(train, owner);
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const std::size_t body = static_cast<std::size_t>(owner[k]);
    const std::string name = body < train.bodies.size() ? fem::body_group_name(static_cast<int>(body))
                                                        : fem::shaft_group_name(static_cast<int>(body - train.bodies.size()));
    const auto g = std::find(solution.group_names.begin(), solution.group_names.end(), name);
    if (g == solution.group_names.end()) continue;
    const auto& candidates = group_vertices[static_cast<std::size_t>(g - solution.group_names.begin())];
    if (candidates.empty()) continue;
    Wire wire;
    wire.colour = owner[k];
    std::vector<std::array<long long, 3>> dofs;
    unsigned last = ~0u;
    for (const Eigen::Vector3d& p : curves[k]) {
      unsigned best = candidates.front();
      double best_distance = std::numeric_limits<double>::infinity();
      for (const unsigned node : candidates) {
        const auto& x = vertices[node];
        const double d = (x[0] - p.x()) * (x[0] - p.x()) + (x[1] - p.y()) * (x[1] - p.y()) + (x[2] - p.z()) * (x[2] - p.z());
        if (d < best_distance) best_distance = d, best = node;
      }
      if (best == last) continue;
      last = best;
      wire.points.emplace_back(vertices[best][0], vertices[best][1], vertices[best][2]);
      dofs.push_back(vertex_dofs[best]);
    }
    out.wires.push_back(std::move(wire));
    out.dofs.push_back(std::move(dofs));
  }
  return out;
}

std::vector<Wire> fem_mode_wires(const fem::Solution& solution, const FemOutline& outline, int mode, double sign) {
  std::vector<Wire> wires = outline.wires;
  if (!solution.fields || mode < 0 || static_cast<std::size_t>(mode) >= solution.fields->modes.size()) return {};
  const dealii::Vector<double>& u = solution.fields->modes[static_cast<std::size_t>(mode)];
  for (std::size_t w = 0; w < wires.size(); ++w) {
    wires[w].displacement.clear();
    for (const auto& d : outline.dofs[w])
      wires[w].displacement.emplace_back(sign * u[static_cast<unsigned>(d[0])], sign * u[static_cast<unsigned>(d[1])],
                                         sign * u[static_cast<unsigned>(d[2])]);
  }
  return wires;
}

}  // namespace gearvib::io

namespace gearvib::fem {

std::string piece_path(const std::string& pvtu_path, int r) {
  return pvtu_path.substr(0, pvtu_path.size() - 5) + "_" + std::to_string(r) + ".vtu";
}

void write_piece_on_this_rank() {
  Unpack message = receive_message(0, kPiecePathTag);
  std::vector<char> path;
  std::vector<double> frequencies;
  message.array(path);
  message.array(frequencies);
  int status = 0;
  std::string what;
  try {
    if (Discretisation* piece = kept_piece().get()) {
      piece->frequencies_hz = Eigen::Map<const Eigen::VectorXd>(frequencies.data(), static_cast<Eigen::Index>(frequencies.size()));
      status = io::write_own_piece(*piece, std::string(path.begin(), path.end()), mpi_rank()) ? 1 : 0;
    }
  } catch (const std::exception& e) {
    status = -1, what = e.what();
  }
  Pack reply;
  reply.value(status);
  reply.array(std::vector<char>(what.begin(), what.end()));
  send_message(reply, 0, kPieceReplyTag, "the answer of rank " + std::to_string(mpi_rank()) + " to the write of its piece");
}

}  // namespace gearvib::fem
