// libFuzzer target: any bytes as a scene. The reader must either accept them (then the model
// must assemble and solve without a crash) or throw InputError with a one-line message.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gearvib;
  lumped::Scene scene;
  try {
    scene = io::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const io::InputError& e) {
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) std::abort();
    return 0;
  }
  // A valid scene: any other exception escaping here is a bug the fuzzer should report.
  const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
  if (system.n_dofs() <= 200) lumped::solve_modes(system);
  return 0;
}
