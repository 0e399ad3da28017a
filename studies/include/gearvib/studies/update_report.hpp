#pragma once
/// \file
/// Writers of an UpdateRun: the updated scene file, update.json, a text table and the report
/// (update.md and update.html beside parameters.svg and delta_f.svg).
#include <string>
#include <vector>

#include "gearvib/studies/update.hpp"

namespace gearvib::studies {

/// The scene file's text `original` with its `[effective]` table (if any) replaced by
/// `effective`, everything else kept as written; a relative `[fem] mesh_file` is rewritten
/// relative to `out_dir`, where the text goes (`scene_dir`: the scene's folder).
std::string updated_scene_text(const std::string& original, const lumped::Effective& effective, const std::string& scene_dir,
                               const std::string& out_dir);

/// Everything the update found as JSON (update.json).
std::string update_json(const UpdateRun& run, const std::string& updated_path);
/// The parameters that moved and both verdicts as text.
std::string update_table(const UpdateRun& run);
/// The files write_update_report() writes (updated.toml and update.json beside them).
std::vector<std::string> update_files();
/// Writes update.md, update.html, parameters.svg, delta_f.svg, parameters.csv and modes.csv into
/// the existing folder `dir`.
void write_update_report(const UpdateRun& run, const std::string& dir, const std::vector<std::string>& inputs);

/// Writes updated.toml (the scene file's text with the fit's `[effective]`, read back and checked
/// to hold exactly those factors), update.json and the report into the existing folder `dir`;
/// returns the updated scene's path. When the fit failed no scene is written (update.json and the
/// report say why) and the path is "".
std::string write_update(const UpdateRun& run, const std::string& dir, const std::vector<std::string>& inputs);

}  // namespace gearvib::studies
