#include "gearvib/fem/read_msh.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

namespace {

/// No gearbox reaches 1000 km; a coordinate beyond this is a unit or export error.
constexpr double kLargestCoordinate = 1e6;

/// Nodes per Gmsh element type 1..19 (0: unknown).
int nodes_of_type(int type) {
  static const int n[] = {0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13};
  return type >= 1 && type <= 19 ? n[type] : 0;
}
int dimension_of_type(int type) {
  static const int d[] = {0, 1, 2, 2, 3, 3, 3, 3, 1, 2, 2, 3, 3, 3, 3, 0, 2, 3, 3, 3};
  return type >= 1 && type <= 19 ? d[type] : -1;
}
const char* name_of_type(int type) {
  switch (type) {
    case 5: case 12: case 17: return "hexahedron";
    case 6: case 13: case 18: return "prism";
    case 7: case 14: case 19: return "pyramid";
    default: return "element";
  }
}

/// Whitespace-separated tokens with their line numbers; every error names the file and line.
class Tokens {
 public:
  Tokens(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& sentence) const {
    throw InputError(source_ + ":" + std::to_string(line_) + ": " + sentence);
  }
  [[noreturn]] void fail_at(int line, const std::string& sentence) const {
    throw InputError(source_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + sentence);
  }
  int line() const { return line_; }
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  std::string_view next(const char* what) {
    skip_space();
    if (pos_ >= text_.size()) fail(std::string("the file ends where ") + what + " should follow (truncated?)");
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  long long integer(const char* what) {
    const auto token = next(what);
    const std::string s(token);
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size()) fail(std::string(what) + " = '" + printable(s) + "': must be an integer");
    return v;
  }
  long long count(const char* what, long long max) {
    const long long v = integer(what);
    if (v < 0 || v > max) fail(std::string(what) + " = " + std::to_string(v) + ": out of range");
    return v;
  }
  double number(const char* what) {
    const auto token = next(what);
    const std::string s(token);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v))
      fail(std::string(what) + " = '" + printable(s) + "': must be a finite number");
    return v;
  }
  /// The rest of the current line (for quoted names).
  std::string rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    return std::string(text_.substr(start, pos_ - start));
  }
  void expect(std::string_view word) {
    const auto t = next(std::string(word).c_str());
    if (t != word) fail("expected " + std::string(word) + ", found '" + printable(t) + "'");
  }
  /// Skips to just after `$End<name>`.
  void skip_section(std::string_view name) {
    const std::string end = "$End" + std::string(name);
    while (true) {
      const auto t = next(end.c_str());
      if (t == end) return;
    }
  }
  static std::string printable(std::string_view s) { return io::printable(s); }
  const std::string& source() const { return source_; }
  std::size_t size() const { return text_.size(); }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

struct RawElement {
  int physical = 0;  // physical tag
  int line = 0;
  std::array<long long, 4> corners{};
  std::array<long long, 6> mid_edge{};  // kCellEdges order
  bool second_order = false;
};

class MshReader {
 public:
  MshReader(std::string_view text, const std::string& source) : t_(text, source) {}

  fem::MeshData read() {
    if (t_.at_end()) t_.fail_at(0, "the mesh file is empty");
    const auto first = t_.next("$MeshFormat");
    if (first != "$MeshFormat")
      t_.fail("not a Gmsh mesh file: it must begin with $MeshFormat (found '" + Tokens::printable(first) + "')");
    const auto version = std::string(t_.next("the MSH version"));
    const long long binary = t_.integer("the file type");
    t_.next("the data size");
    if (binary != 0)
      t_.fail("binary MSH files are not read: write it as ASCII (Gmsh: Mesh.Binary = 0, or "
              "gmsh FILE -save -format msh41)");
    if (version == "4.1") v4_ = true;
    else if (version == "2.2" || version == "2.1" || version == "2") v4_ = false;
    else
      t_.fail("MSH version " + Tokens::printable(version) + " is not read: write MSH 4.1 or 2.2 (ASCII)");
    t_.expect("$EndMeshFormat");

    while (!t_.at_end()) {
      const auto section = std::string(t_.next("a section"));
      if (section == "$PhysicalNames") physical_names();
      else if (section == "$Entities") entities();
      else if (section == "$Nodes") nodes();
      else if (section == "$Elements") elements();
      else if (section.size() > 1 && section[0] == '$') t_.skip_section(section.substr(1));
      else t_.fail("expected a section such as $Nodes, found '" + Tokens::printable(section) + "'");
    }
    return build();
  }

 private:
  Tokens t_;
  bool v4_ = true;
  std::map<int, std::pair<std::string, int>> volume_names_;  // physical tag → (name, line)
  std::map<int, std::vector<int>> volume_entity_tags_;       // v4: volume entity → physical tags
  std::unordered_map<long long, int> node_index_;
  std::vector<Eigen::Vector3d> nodes_;
  std::vector<RawElement> elements_;
  bool seen_nodes_ = false, seen_elements_ = false;

  long long max_count() const { return static_cast<long long>(t_.size() / 2 + 16); }

  void physical_names() {
    const long long n = t_.count("the number of physical names", max_count());
    for (long long k = 0; k < n; ++k) {
      const long long dim = t_.integer("a physical dimension");
      const long long tag = t_.integer("a physical tag");
      const int line = t_.line();
      std::string rest = t_.rest_of_line();
      const auto open = rest.find('"'), close = rest.rfind('"');
      if (open == std::string::npos || close == open)
        t_.fail("physical name of tag " + std::to_string(tag) + " must be in double quotes");
      const std::string name = rest.substr(open + 1, close - open - 1);
      if (dim != 3) continue;
      for (const auto& [other_tag, entry] : volume_names_)
        if (entry.first == name)
          t_.fail("physical volume name '" + Tokens::printable(name) + "' is given to tags " +
                  std::to_string(other_tag) + " and " + std::to_string(tag));
      volume_names_[static_cast<int>(tag)] = {name, line};
    }
    t_.expect("$EndPhysicalNames");
  }

  void entities() {
    if (!v4_) t_.fail("$Entities in an MSH 2 file");
    long long counts[4];
    for (auto& c : counts) c = t_.count("an entity count", max_count());
    for (int dim = 0; dim < 4; ++dim)
      for (long long e = 0; e < counts[dim]; ++e) {
        const long long tag = t_.integer("an entity tag");
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) t_.number("an entity bounding box");
        const long long n_physical = t_.count("the number of physical tags", max_count());
        std::vector<int> physical;
        for (long long k = 0; k < n_physical; ++k) physical.push_back(static_cast<int>(t_.integer("a physical tag")));
        if (dim > 0) {
          const long long n_bound = t_.count("the number of bounding entities", max_count());
          for (long long k = 0; k < n_bound; ++k) t_.integer("a bounding entity");
        }
        if (dim == 3) {
          if (physical.size() > 1)
            t_.fail("volume " + std::to_string(tag) + " belongs to " + std::to_string(physical.size()) +
                    " physical volumes: each volume must belong to exactly one body");
          volume_entity_tags_[static_cast<int>(tag)] = physical;
        }
      }
    t_.expect("$EndEntities");
  }

  void add_node(long long tag, const Eigen::Vector3d& x) {
    if (!node_index_.emplace(tag, static_cast<int>(nodes_.size())).second)
      t_.fail("node " + std::to_string(tag) + " is defined twice");
    nodes_.push_back(x);
  }
  Eigen::Vector3d point() {
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) {
      x(k) = t_.number("a node coordinate");
      // finite but absurd: cell volumes would overflow to inf and read as degenerate
      if (std::abs(x(k)) > kLargestCoordinate)
        t_.fail("a node coordinate = " + io::format("%.4g", x(k)) + ": beyond 1e6 m from the origin (gearvib reads metres)");
    }
    return x;
  }

  void nodes() {
    seen_nodes_ = true;
    if (v4_) {
      const long long blocks = t_.count("the number of node blocks", max_count());
      t_.count("the number of nodes", max_count());
      t_.integer("the smallest node tag");
      t_.integer("the largest node tag");
      for (long long b = 0; b < blocks; ++b) {
        const long long dim = t_.integer("a block's entity dimension");
        t_.integer("a block's entity tag");
        const long long parametric = t_.integer("a block's parametric flag");
        const long long n = t_.count("a block's node count", max_count());
        std::vector<long long> tags(static_cast<std::size_t>(n));
        for (auto& tag : tags) tag = t_.integer("a node tag");
        for (long long k = 0; k < n; ++k) {
          add_node(tags[static_cast<std::size_t>(k)], point());
          if (parametric) for (long long p = 0; p < dim; ++p) t_.number("a parametric coordinate");
        }
      }
    } else {
      const long long n = t_.count("the number of nodes", max_count());
      for (long long k = 0; k < n; ++k) {
        const long long tag = t_.integer("a node tag");
        add_node(tag, point());
      }
    }
    t_.expect("$EndNodes");
  }

  void volume_element(int type, int physical, int line, const std::vector<long long>& nodes) {
    if (type != 4 && type != 11)
      t_.fail_at(line, std::string("a volume element of type ") + std::to_string(type) + " (" +
                           name_of_type(type) + "): only tetrahedra (types 4 and 11) are supported");
    RawElement e;
    e.physical = physical;
    e.line = line;
    e.second_order = type == 11;
    for (int k = 0; k < 4; ++k) e.corners[k] = nodes[static_cast<std::size_t>(k)];
    if (e.second_order)
      for (int m = 0; m < 6; ++m) e.mid_edge[m] = nodes[static_cast<std::size_t>(fem::kGmshMidEdgeNode[m])];
    elements_.push_back(e);
  }

  void elements() {
    seen_elements_ = true;
    std::vector<long long> nodes;
    if (v4_) {
      const long long blocks = t_.count("the number of element blocks", max_count());
      t_.count("the number of elements", max_count());
      t_.integer("the smallest element tag");
      t_.integer("the largest element tag");
      for (long long b = 0; b < blocks; ++b) {
        const long long dim = t_.integer("a block's entity dimension");
        const long long entity = t_.integer("a block's entity tag");
        const long long type = t_.integer("a block's element type");
        const long long n = t_.count("a block's element count", max_count());
        const int per = nodes_of_type(static_cast<int>(type));
        if (per == 0) t_.fail("element type " + std::to_string(type) + " is not supported");
        if (dimension_of_type(static_cast<int>(type)) != dim)
          t_.fail("element type " + std::to_string(type) + " in a block of dimension " + std::to_string(dim));
        int physical = 0;
        if (dim == 3) {
          const auto it = volume_entity_tags_.find(static_cast<int>(entity));
          if (it == volume_entity_tags_.end() || it->second.empty())
            t_.fail("volume " + std::to_string(entity) + " has elements but no physical volume: "
                    "put every volume in the physical group of its body");
          physical = it->second.front();
        }
        for (long long k = 0; k < n; ++k) {
          t_.integer("an element tag");
          const int line = t_.line();
          nodes.assign(static_cast<std::size_t>(per), 0);
          for (auto& node : nodes) node = t_.integer("an element node");
          if (dim == 3) volume_element(static_cast<int>(type), physical, line, nodes);
        }
      }
    } else {
      const long long n = t_.count("the number of elements", max_count());
      for (long long k = 0; k < n; ++k) {
        t_.integer("an element tag");
        const int line = t_.line();
        const long long type = t_.integer("an element type");
        const long long n_tags = t_.count("the number of element tags", 100);
        std::vector<long long> tags(static_cast<std::size_t>(n_tags));
        for (auto& tag : tags) tag = t_.integer("an element tag");
        const int per = nodes_of_type(static_cast<int>(type));
        if (per == 0) t_.fail("element type " + std::to_string(type) + " is not supported");
        nodes.assign(static_cast<std::size_t>(per), 0);
        for (auto& node : nodes) node = t_.integer("an element node");
        if (dimension_of_type(static_cast<int>(type)) != 3) continue;
        if (tags.empty() || tags[0] == 0)
          t_.fail_at(line, "a volume element without a physical volume: put every volume in the "
                           "physical group of its body");
        volume_element(static_cast<int>(type), static_cast<int>(tags[0]), line, nodes);
      }
    }
    t_.expect("$EndElements");
  }

  fem::MeshData build() {
    if (!seen_nodes_) t_.fail_at(0, "the mesh file has no $Nodes section");
    if (!seen_elements_) t_.fail_at(0, "the mesh file has no $Elements section");
    fem::MeshData mesh;
    mesh.source = t_.source();
    std::map<int, int> group_of_tag;
    for (const auto& [tag, entry] : volume_names_) {
      group_of_tag[tag] = static_cast<int>(mesh.groups.size());
      mesh.groups.push_back({tag, entry.first});
    }
    // Unnamed physical volumes of v4 entities are named by the check below when they have cells.
    std::vector<int> compact(nodes_.size(), -1);
    for (const RawElement& e : elements_) {
      const auto g = group_of_tag.find(e.physical);
      if (g == group_of_tag.end())
        t_.fail_at(e.line, "physical volume " + std::to_string(e.physical) +
                               " has no name in $PhysicalNames: name each body's volume "
                               "(pinion_1, gear_1, countershaft_1, …)");
      std::array<int, 4> cell{};
      for (int k = 0; k < 4; ++k) {
        const auto it = node_index_.find(e.corners[k]);
        if (it == node_index_.end())
          t_.fail_at(e.line, "an element refers to node " + std::to_string(e.corners[k]) +
                                 ", which $Nodes does not define");
        int& c = compact[static_cast<std::size_t>(it->second)];
        if (c < 0) {
          c = static_cast<int>(mesh.nodes.size());
          mesh.nodes.push_back(nodes_[static_cast<std::size_t>(it->second)]);
        }
        cell[k] = c;
      }
      mesh.cells.push_back(cell);
      mesh.cell_group.push_back(g->second);
      if (e.second_order) ++mesh.n_second_order_cells;
    }
    // Second-order cells keep their mid-edge nodes (tet4 cells of a mixed file: the midpoints).
    if (mesh.n_second_order_cells > 0) {
      mesh.mid_edge.resize(mesh.cells.size());
      for (std::size_t c = 0; c < elements_.size(); ++c)
        for (int m = 0; m < 6; ++m) {
          const RawElement& e = elements_[c];
          if (!e.second_order) {
            mesh.mid_edge[c][m] = 0.5 * (mesh.nodes[static_cast<std::size_t>(mesh.cells[c][fem::kCellEdges[m][0]])] +
                                         mesh.nodes[static_cast<std::size_t>(mesh.cells[c][fem::kCellEdges[m][1]])]);
            continue;
          }
          const auto it = node_index_.find(e.mid_edge[m]);
          if (it == node_index_.end())
            t_.fail_at(e.line, "an element refers to node " + std::to_string(e.mid_edge[m]) + ", which $Nodes does not define");
          mesh.mid_edge[c][m] = nodes_[static_cast<std::size_t>(it->second)];
        }
    }
    fem::check_mesh(mesh);
    return mesh;
  }
};

}  // namespace

fem::MeshData parse_msh(std::string_view text, const std::string& source_name) {
  return MshReader(text, source_name).read();
}

fem::MeshData read_msh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path + ": cannot read the mesh: no such file");
  if (!fs::is_regular_file(status)) throw InputError(path + ": cannot read the mesh: not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the mesh: permission denied or unreadable");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_msh(buffer.str(), path);
}

}  // namespace gearvib::io
