#include "gearvib/lumped/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::lumped {

namespace {

std::string full_precision(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  std::string s = text;
  // TOML needs a '.' or an exponent for a float.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  Calibration read() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) fail("", "cannot open the calibration file (give the path of a file that compare wrote)");
    std::stringstream text;
    text << in.rdbuf();
    toml::table root;
    try {
      root = toml::parse(text.str(), path_);
    } catch (const toml::parse_error& e) {
      fail("", "not a calibration file: line " + std::to_string(e.source().begin.line) + ": " +
                   std::string(e.description()));
    }
    for (const auto& [key, node] : root)
      if (key != "format" && key != "origin" && key != "coordinates" && key != "structure" && key != "body")
        fail(std::string(key.str()), "unknown key (a calibration file has format, origin, coordinates, structure, [[body]])");
    Calibration c;
    c.source = path_;
    const auto format = root["format"].value<std::string>();
    if (!format || *format != kCalibrationFormat)
      fail("format", std::string("must be \"") + kCalibrationFormat + "\"" +
                         (format ? ", found \"" + io::printable(*format) + "\" (write it again with gearvib compare)" : std::string(", missing")));
    c.origin = root["origin"].value_or(std::string());
    const toml::array* coordinates = root["coordinates"].as_array();
    if (!coordinates || coordinates->empty()) fail("coordinates", "must be a non-empty array of coordinate labels");
    for (std::size_t k = 0; k < coordinates->size(); ++k) {
      const auto label = (*coordinates)[k].value<std::string>();
      if (!label) fail("coordinates[" + std::to_string(k + 1) + "]", "must be a string");
      c.coordinates.push_back(*label);
    }
    const auto n = static_cast<Eigen::Index>(c.coordinates.size());
    c.structure = matrix(root["structure"].as_array(), n, "structure");
    const toml::array* bodies = root["body"].as_array();
    if (!bodies) fail("body", "must be an array of tables [[body]], one per gear body");
    for (std::size_t k = 0; k < bodies->size(); ++k) {
      const std::string key = "body[" + std::to_string(k + 1) + "]";
      const toml::table* t = (*bodies)[k].as_table();
      if (!t) fail(key, "must be a table");
      for (const auto& [name, node] : *t)
        if (name != "name" && name != "patch_angle" && name != "mesh_transfer" && name != "mesh_compliance")
          fail(key + "." + std::string(name.str()), "unknown key (a body has name, patch_angle, mesh_transfer, mesh_compliance)");
      CalibratedBody body;
      const auto name = (*t)["name"].value<std::string>();
      if (!name) fail(key + ".name", "must be the body's name (pinion1, gear1, ...)");
      body.name = *name;
      const toml::node* angle = t->get("patch_angle");
      if (!angle) fail(key + ".patch_angle", "missing (rad)");
      body.patch_angle = number(*angle, key + ".patch_angle");
      body.transfer = matrix((*t)["mesh_transfer"].as_array(), 6, key + ".mesh_transfer");
      body.compliance = matrix((*t)["mesh_compliance"].as_array(), 6, key + ".mesh_compliance");
      c.bodies.push_back(body);
    }
    return c;
  }

 private:
  std::string path_;

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const {
    throw io::InputError(path_ + ": " + (key.empty() ? "" : key + ": ") + rule, key);
  }
  /// An n × n array of arrays of numbers; symmetric to 1e-9 of its largest entry where
  /// `symmetric` (every matrix of the file but a transfer).
  Eigen::MatrixXd matrix(const toml::array* rows, Eigen::Index n, const std::string& key) const {
    if (!rows || static_cast<Eigen::Index>(rows->size()) != n)
      fail(key, "must be an array of " + std::to_string(n) + " rows of " + std::to_string(n) + " numbers");
    Eigen::MatrixXd m(n, n);
    double top = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::string row_key = key + "[" + std::to_string(i + 1) + "]";
      const toml::array* row = (*rows)[static_cast<std::size_t>(i)].as_array();
      if (!row || static_cast<Eigen::Index>(row->size()) != n) fail(row_key, "must be an array of " + std::to_string(n) + " numbers");
      for (Eigen::Index j = 0; j < n; ++j) {
        m(i, j) = number((*row)[static_cast<std::size_t>(j)], row_key + "[" + std::to_string(j + 1) + "]");
        top = std::max(top, std::abs(m(i, j)));
      }
    }
    if (key.find("transfer") != std::string::npos) return m;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < i; ++j)
        if (std::abs(m(i, j) - m(j, i)) > 1e-9 * top)
          fail(key + "[" + std::to_string(i + 1) + "][" + std::to_string(j + 1) + "]",
               io::format_number(m(i, j)) + ": the matrix must be symmetric (entry [" + std::to_string(j + 1) + "][" +
                   std::to_string(i + 1) + "] is " + io::format_number(m(j, i)) + ")");
    return m;
  }
  double number(const toml::node& node, const std::string& key) const {
    double v = 0.0;
    if (const auto* d = node.as_floating_point()) v = d->get();
    else if (const auto* i = node.as_integer()) v = static_cast<double>(i->get());
    else fail(key, "must be a number");
    if (!std::isfinite(v)) fail(key, io::format_number(v) + ": must be finite");
    return v;
  }
};

}  // namespace

Calibration read_calibration(const std::string& path) { return Reader(path).read(); }

namespace {

void write_matrix(std::ostringstream& out, const Eigen::MatrixXd& m, const char* indent) {
  out << "[\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out << indent << "  [";
    for (Eigen::Index j = 0; j < m.cols(); ++j) out << (j ? ", " : "") << full_precision(m(i, j));
    out << "],\n";
  }
  out << indent << "]\n";
}

/// The rotation about X by `angle`, on a 6-vector (translations and rotations alike).
Eigen::Matrix<double, 6, 6> turn(double angle) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r(1, 1) = r(2, 2) = std::cos(angle);
  r(2, 1) = std::sin(angle), r(1, 2) = -std::sin(angle);
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
  t.topLeftCorner<3, 3>() = r;
  t.bottomRightCorner<3, 3>() = r;
  return t;
}

}  // namespace

std::pair<Eigen::Matrix<double, 12, 1>, double> calibrated_mesh(const Calibration& c, int mesh,
                                                                const Eigen::Matrix<double, 12, 1>& w,
                                                                const Eigen::Vector3d& pitch_point,
                                                                const Eigen::Vector3d& pinion_centre,
                                                                const Eigen::Vector3d& gear_centre, double k_m) {
  Eigen::Matrix<double, 12, 1> v;
  double compliance = 0.0;
  for (int side = 0; side < 2; ++side) {
    const CalibratedBody& body = c.bodies.at(static_cast<std::size_t>(2 * mesh + side));
    const Eigen::Vector3d d = pitch_point - (side == 0 ? pinion_centre : gear_centre);
    const Eigen::Matrix<double, 6, 6> r = turn(std::atan2(d.z(), d.y()) - body.patch_angle);
    const Eigen::Matrix<double, 6, 1> local = r.transpose() * w.segment<6>(6 * side);  // in the calibrated frame
    v.segment<6>(6 * side) = r * (body.transfer.transpose() * local);
    compliance += local.dot(body.compliance * local);
  }
  return {v, 1.0 / (1.0 / k_m + compliance)};
}

std::string calibration_text(const Calibration& c) {
  std::ostringstream out;
  out << "# gearvib FE-calibrated stiffness: use it with a scene's [calibration] stiffness_file.\n"
         "# structure: every stiffness but the meshes' (shafts, gear discs, bearings, engine and load\n"
         "# springs) on the lumped coordinates, each body's its FE mass-weighted rigid motion (N/m, N,\n"
         "# N m/rad); per body the path to the teeth node of its mesh. See\n"
         "# lumped/include/gearvib/lumped/calibration.hpp.\n";
  out << "format = \"" << kCalibrationFormat << "\"\n";
  std::string origin;
  for (const char ch : c.origin) origin += ch == '"' || ch == '\\' ? '\'' : static_cast<unsigned char>(ch) < 0x20 ? ' ' : ch;
  out << "origin = \"" << origin << "\"\n";
  out << "coordinates = [";
  for (std::size_t k = 0; k < c.coordinates.size(); ++k) out << (k ? ", " : "") << '"' << c.coordinates[k] << '"';
  out << "]\nstructure = ";
  write_matrix(out, c.structure, "");
  for (const CalibratedBody& b : c.bodies) {
    out << "\n[[body]]\nname = \"" << b.name << "\"\npatch_angle = " << full_precision(b.patch_angle) << "\nmesh_transfer = ";
    write_matrix(out, b.transfer, "");
    out << "mesh_compliance = ";
    write_matrix(out, b.compliance, "");
  }
  return out.str();
}

}  // namespace gearvib::lumped
