#pragma once
/// \file
/// Reading scene files (TOML, docs/scene.md) into validated Scene values.

#include <stdexcept>
#include <string>
#include <string_view>

#include "gearvib/core/error.hpp"
#include "gearvib/lumped/scene.hpp"

namespace gearvib::io {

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
