// libFuzzer target: any bytes as a Gmsh mesh file. The reader must either accept them (then the
// mesh must pass check_mesh() or be refused by it, and its statistics and connected pieces must
// compute without a crash) or throw InputError with a one-line message naming the source.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gearvib/core/error.hpp"
#include "gearvib/fem/mesh_data.hpp"
#include "gearvib/fem/read_msh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gearvib;
  const auto one_line = [](const io::InputError& e) {
    const std::string_view message = e.what();
    if (message.find('\n') != std::string_view::npos || message.rfind("fuzz.msh", 0) != 0) std::abort();
  };
  fem::MeshData mesh;
  try {
    mesh = io::parse_msh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.msh");
  } catch (const io::InputError& e) {
    one_line(e);
    return 0;
  }
  try {
    fem::check_mesh(mesh);
  } catch (const io::InputError& e) {
    one_line(e);
    return 0;
  }
  fem::mesh_statistics_table(fem::mesh_statistics(mesh));
  for (int g = -1; g < static_cast<int>(mesh.groups.size()); ++g) fem::n_connected_pieces(mesh, g);
  fem::representative_size(mesh);
  return 0;
}
