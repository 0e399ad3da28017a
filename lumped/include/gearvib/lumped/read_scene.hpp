#pragma once
/// \file
/// Reading scene files (TOML, ../shared/SCENE.md) into validated Scene values.

#include <stdexcept>
#include <string>
#include <string_view>

#include "gearvib/lumped/scene.hpp"

namespace gearvib::io {

/// Bad user input (a scene, a flag, a mesh file). Its text is one line that names the file,
/// the line where known, the key path, the value and the violated rule.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a scene file must describe.
enum class SceneContent {
  transmission,             ///< a gear train: [material], [engine], [load], [[mesh]], …
  transmission_or_material  ///< that, or [material] (and [fem]) alone, for free elastic bodies
};
/// Reads and validates the scene file at `path`. Throws InputError for a missing, unreadable
/// or oversized file, malformed TOML, an unknown or misspelt key, a missing required key, a
/// wrong type, or a value that violates a rule of first_validation_issue().
lumped::Scene read_scene(const std::string& path,
                         SceneContent content = SceneContent::transmission);

/// As read_scene(), from TOML text; `source_name` stands for the file in messages.
lumped::Scene parse_scene(std::string_view text, const std::string& source_name,
                          SceneContent content = SceneContent::transmission);

}  // namespace gearvib::io
