#include "gearvib/core/table.hpp"

#include <sstream>

#include "gearvib/core/text.hpp"

namespace gearvib::io {

std::string Table::csv() const {
  std::ostringstream s;
  const auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < cells.size(); ++k) s << (k ? "," : "") << csv_quote(cells[k]);
    s << "\n";
  };
  line(header);
  for (const auto& r : rows) line(r);
  return s.str();
}

std::string Table::markdown() const {
  std::ostringstream s;
  s << "|";
  for (const auto& h : header) s << " " << h << " |";
  s << "\n|";
  for (std::size_t k = 0; k < header.size(); ++k) s << " --- |";
  s << "\n";
  for (const auto& r : rows) {
    s << "|";
    for (const auto& c : r) s << " " << c << " |";
    s << "\n";
  }
  return s.str();
}

std::string Table::html() const {
  std::ostringstream s;
  s << "<table><tr>";
  for (const auto& h : header) s << "<th>" << xml_escape(h) << "</th>";
  s << "</tr>\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const bool bad = i < highlight.size() && highlight[i], noted = i < note.size() && note[i];
    s << "<tr" << (bad ? " class=\"bad\"" : noted ? " class=\"note\"" : "") << ">";
    for (const auto& c : rows[i]) s << "<td>" << xml_escape(c) << "</td>";
    s << "</tr>\n";
  }
  s << "</table>\n";
  return s.str();
}

}  // namespace gearvib::io
