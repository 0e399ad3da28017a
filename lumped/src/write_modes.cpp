#include "gearvib/lumped/write_modes.hpp"

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

namespace {

constexpr const char* kFamilyColumn[4] = {"u_x", "u_y,u_z", "theta_x", "theta_y,theta_z"};
constexpr const char* kFamilyKey[4] = {"u_x", "u_y_u_z", "theta_x", "theta_y_theta_z"};

}  // namespace

std::string modes_table(const ModesReport& r) {
  const auto& system = *r.system;
  const auto& modes = *r.modes;
  const auto& classes = *r.classes;
  std::ostringstream out;
  if (!r.title.empty()) out << r.title << "\n";
  out << system.n_dofs() << " coordinates";
  if (r.n_rigid_shafts > 0)
    out << " (" << r.n_rigid_shafts << " quasi-rigid counter-shaft" << (r.n_rigid_shafts > 1 ? "s" : "") << ")";
  out << ", " << modes.n_rigid << " rigid-body modes, " << (modes.n_modes() - modes.n_rigid)
      << " flexible\n";
  out << "max relative residual " << format("%.1e", modes.max_residual) << ", |Phi^T M Phi - I| "
      << format("%.1e", modes.orthogonality_error) << ", status " << gearvib::to_string(modes.status)
      << "\n";
  out << modes.precision << " precision, omega^2 range " << format("%.1e", modes.condition)
      << ", frequencies keep >= " << format("%.1f", modes.min_digits) << " significant digits\n\n";
  char line[512];
  std::snprintf(line, sizeof line, "%5s %12s  %-10s  %-14s %-14s %-14s %-16s %s\n", "mode", "f (Hz)",
                "family", kFamilyColumn[0], kFamilyColumn[1], kFamilyColumn[2], kFamilyColumn[3],
                "mesh strain energy");
  out << line;
  for (int m = 0; m < modes.n_modes(); ++m) {
    const auto& c = classes[m];
    const std::string f = c.rigid ? "0 (rigid)" : format("%.2f", modes.frequencies_hz(m));
    std::snprintf(line, sizeof line, "%5d %12s  %-10s  %-14s %-14s %-14s %-16s %s", m + 1, f.c_str(),
                  c.dominant_name(), lumped::format_locations(c.locations[0]).c_str(),
                  lumped::format_locations(c.locations[1]).c_str(),
                  lumped::format_locations(c.locations[2]).c_str(),
                  lumped::format_locations(c.locations[3]).c_str(),
                  lumped::format_mesh_energy(c).c_str());
    std::string text(line);
    text.erase(text.find_last_not_of(' ') + 1);
    out << text << '\n';
  }
  out << "\nColumns u_x ... theta_y,theta_z: the gear pair locations taking part in that motion\n"
         "(entry >= 0.1 of the mode's largest), (i) when pinion and gear of pair i are out of\n"
         "phase. family: the motion holding >= 60% of the kinetic energy, else coupled.\n"
         "mesh strain energy: meshes holding >= 5% of the mode's strain energy, with the sign\n"
         "of their deflection delta_i.\n";
  return out.str();
}

std::string modes_json(const ModesReport& r) {
  const auto& system = *r.system;
  const auto& modes = *r.modes;
  const auto& classes = *r.classes;
  nlohmann::ordered_json j;
  j["title"] = r.title;
  j["scene"] = r.source;
  j["dofs"] = system.n_dofs();
  j["coordinates"] = nlohmann::json::array();
  for (const auto& c : system.coordinates) j["coordinates"].push_back(c.label);
  j["frequencies_hz"] = std::vector<double>(modes.frequencies_hz.data(),
                                            modes.frequencies_hz.data() + modes.n_modes());
  j["eigenvalues_rad2_per_s2"] =
      std::vector<double>(modes.eigenvalues.data(), modes.eigenvalues.data() + modes.n_modes());
  j["rigid_body_modes"] = modes.n_rigid;
  j["precision"] = modes.precision;
  j["condition"] = modes.condition;
  j["min_digits"] = modes.min_digits;
  j["digits"] = std::vector<double>(modes.digits.data(), modes.digits.data() + modes.n_modes());
  j["max_residual"] = modes.max_residual;
  j["orthogonality_error"] = modes.orthogonality_error;
  j["status"] = gearvib::to_string(modes.status);
  j["message"] = modes.message;
  auto& shapes = j["shapes"] = nlohmann::json::array();
  for (int m = 0; m < modes.n_modes(); ++m) {
    const Eigen::VectorXd col = modes.shapes.col(m);
    shapes.push_back(std::vector<double>(col.data(), col.data() + col.size()));
  }
  j["full_dofs"] = system.n_full_dofs();
  j["full_coordinates"] = nlohmann::json::array();
  for (const auto& c : system.full_coordinates) j["full_coordinates"].push_back(c.label);
  auto& list = j["modes"] = nlohmann::json::array();
  for (int m = 0; m < modes.n_modes(); ++m) {
    const auto& c = classes[m];
    nlohmann::ordered_json entry;
    entry["mode"] = m + 1;
    entry["frequency_hz"] = modes.frequencies_hz(m);
    entry["rigid"] = c.rigid;
    entry["dominant"] = c.dominant_name();
    for (int f = 0; f < 4; ++f)
      entry["energy_share"][lumped::to_string(static_cast<lumped::Family>(f))] = c.energy_share[f];
    entry["mesh_deflection"] = c.mesh_deflection;
    entry["mesh_energy_share"] = c.mesh_energy_share;
    for (int f = 0; f < 4; ++f) {
      auto& locations = entry["locations"][kFamilyKey[f]] = nlohmann::json::array();
      for (const auto& p : c.locations[f])
        locations.push_back({{"location", p.location}, {"out_of_phase", p.out_of_phase}});
    }
    list.push_back(entry);
  }
  return j.dump(1) + "\n";
}

std::string modes_csv(const ModesReport& r) {
  const auto& modes = *r.modes;
  const auto& classes = *r.classes;
  std::ostringstream out;
  out << "mode,frequency_hz,digits,rigid,dominant,share_axial,share_transverse,share_torsional,"
         "share_tilt,u_x,u_y_u_z,theta_x,theta_y_theta_z,mesh_strain_energy\n";
  for (int m = 0; m < modes.n_modes(); ++m) {
    const auto& c = classes[m];
    out << m + 1 << ',' << format_number(modes.frequencies_hz(m)) << ','
        << format("%.1f", modes.digits(m)) << ',' << (c.rigid ? "true" : "false") << ',' << c.dominant_name();
    for (double s : c.energy_share) out << ',' << format_number(s);
    for (const auto& l : c.locations) out << ',' << csv_quote(lumped::format_locations(l));
    out << ',' << csv_quote(lumped::format_mesh_energy(c));
    out << '\n';
  }
  return out.str();
}

}  // namespace gearvib::io
