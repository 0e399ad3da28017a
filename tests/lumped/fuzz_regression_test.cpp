// Replays every input in tests/lumped/fuzz_regressions/ (crashers found by
// scripts/fuzz-scene.sh, and hand-made hostile files): each is accepted or rejected with a
// one-line InputError that names the source, never a crash or another exception.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"

namespace gearvib {
namespace {

TEST(FuzzRegressions, EveryInputIsAcceptedOrRejectedInOneLine) {
  const auto dir = std::filesystem::path(GEARVIB_SOURCE_DIR) / "tests/lumped/fuzz_regressions";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    ++count;
    try {
      const lumped::Scene scene = io::parse_scene(text.str(), "fuzz.toml");
      const lumped::ModalResult r = lumped::solve_modes(lumped::assemble(lumped::make_gear_train(scene)));
      EXPECT_NE(r.status, gearvib::Status::failed) << entry.path() << ": " << r.message;
    } catch (const io::InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << entry.path() << ": " << message;
      EXPECT_EQ(message.rfind("fuzz.toml", 0), 0u) << entry.path() << ": " << message;
    }
  }
  EXPECT_GE(count, 1);
}

}  // namespace
}  // namespace gearvib
