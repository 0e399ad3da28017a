#include "gearvib/core/document.hpp"

#include <sstream>

#include "gearvib/core/text.hpp"

namespace gearvib::io {

void Document::heading(int level, const std::string& text) {
  Block b;
  b.kind = Kind::heading;
  b.level = level < 2 ? 2 : level > 6 ? 6 : level;
  b.text = text;
  blocks_.push_back(std::move(b));
}

void Document::paragraph(const std::string& text, Tone tone, const std::string& label) {
  Block b;
  b.text = text;
  b.tone = tone;
  b.label = label;
  blocks_.push_back(std::move(b));
}

void Document::list(const std::vector<std::string>& items) {
  if (items.empty()) return;
  Block b;
  b.kind = Kind::list;
  b.items = items;
  blocks_.push_back(std::move(b));
}

void Document::table(const Table& table) {
  Block b;
  b.kind = Kind::table;
  b.table = table;
  blocks_.push_back(std::move(b));
}

void Document::figure(const std::string& file, const std::string& caption, const std::string& svg) {
  Block b;
  b.kind = Kind::figure;
  b.file = file;
  b.text = caption;
  b.svg = svg;
  blocks_.push_back(std::move(b));
}

void Document::files(const std::vector<std::string>& names) {
  if (names.empty()) return;
  Block b;
  b.kind = Kind::files;
  b.items = names;
  blocks_.push_back(std::move(b));
}

std::string Document::markdown() const {
  std::ostringstream md;
  md << "# " << title_ << "\n\n";
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::heading: md << std::string(static_cast<std::size_t>(b.level), '#') << " " << b.text << "\n\n"; break;
      case Kind::paragraph: {
        const bool bold = b.tone == Tone::strong || b.tone == Tone::pass || b.tone == Tone::fail;
        if (!b.label.empty()) md << "**" << b.label << "**: ";
        md << (bold ? "**" : "") << b.text << (bold ? "**" : "") << "\n\n";
        break;
      }
      case Kind::list:
        for (const auto& item : b.items) md << "- " << item << "\n";
        md << "\n";
        break;
      case Kind::table: md << b.table.markdown() << "\n"; break;
      case Kind::figure: md << "![" << b.text << "](" << b.file << ")\n\n"; break;
      case Kind::files: {
        md << "Data:";
        for (std::size_t k = 0; k < b.items.size(); ++k) md << (k ? ", `" : " `") << b.items[k] << "`";
        md << "\n\n";
        break;
      }
    }
  }
  return md.str();
}

std::string Document::html(const std::string& style) const {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << xml_escape(title_) << "</title>\n<style>\n"
       << style << "\n</style></head><body>\n<h1>" << xml_escape(title_) << "</h1>\n";
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::heading: html << "<h" << b.level << ">" << xml_escape(b.text) << "</h" << b.level << ">\n"; break;
      case Kind::paragraph: {
        const char* cls = b.tone == Tone::pass ? " class=\"verdict pass\"" : b.tone == Tone::fail ? " class=\"verdict fail\""
                          : b.tone == Tone::lead ? " class=\"causes\"" : "";
        html << "<p" << cls << ">";
        if (!b.label.empty()) html << "<b>" << xml_escape(b.label) << "</b>: ";
        html << (b.tone == Tone::strong ? "<b>" : "") << xml_escape(b.text) << (b.tone == Tone::strong ? "</b>" : "") << "</p>\n";
        break;
      }
      case Kind::list:
        html << "<ul>";
        for (const auto& item : b.items) html << "<li>" << xml_escape(item) << "</li>";
        html << "</ul>\n";
        break;
      case Kind::table: html << b.table.html(); break;
      case Kind::figure:
        if (!b.svg.empty())
          html << b.svg;
        else
          html << "<img src=\"" << xml_escape(b.file) << "\" loading=\"lazy\" alt=\"" << xml_escape(b.text) << "\" style=\"max-width:100%\">\n";
        break;
      case Kind::files: {
        html << "<p>Data:";
        for (std::size_t k = 0; k < b.items.size(); ++k)
          html << (k ? ", " : " ") << "<a href=\"" << xml_escape(b.items[k]) << "\">" << xml_escape(b.items[k]) << "</a>";
        html << "</p>\n";
        break;
      }
    }
  }
  html << "</body></html>\n";
  return html.str();
}

}  // namespace gearvib::io
