#pragma once
/// \file
/// Escaping of text for the formats gearvib writes, and of user text for one-line messages.

#include <string>
#include <string_view>
#include <vector>

namespace gearvib::io {

/// `<`, `>`, `&` and `"` as XML entities: for SVG, HTML and VTU text and attributes.
std::string xml_escape(std::string_view text);
/// A CSV field: quoted (with "" for ") when it holds a comma, a quote or a newline.
std::string csv_quote(std::string_view text);
/// `text` as a TOML basic string, quotes included (\" \\ and control characters escaped).
std::string toml_quote(std::string_view text);
/// User text made safe for a one-line message: control characters escaped (\n, \t, \x01),
/// text longer than `limit` characters cut with "...".
std::string printable(std::string_view text, std::size_t limit = 60);

/// Levenshtein distance (insertions, deletions, substitutions) between two names.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate nearest to `name` for a "did you mean" hint: within 2 edits and a third of
/// its length (at least 1); "" when none is that close.
std::string closest_name(std::string_view name, const std::vector<std::string>& candidates);
/// " (did you mean 'x'?)" with x = closest_name(name, candidates), or "" when none is close.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace gearvib::io
