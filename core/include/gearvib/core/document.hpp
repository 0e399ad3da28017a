#pragma once
/// \file
/// A report as a list of blocks (headings, paragraphs, lists, tables, figures, data files),
/// rendered to Markdown and to HTML from the same blocks: both carry the same headings, the same
/// text and the same tables.

#include <string>
#include <vector>

#include "gearvib/core/table.hpp"

namespace gearvib::io {

class Document {
 public:
  /// How a paragraph stands out: a verdict that passes or fails, the lead paragraph, bold.
  enum class Tone { plain, lead, strong, pass, fail };

  explicit Document(std::string title) : title_(std::move(title)) {}
  /// A heading of level 2 or more (the title is level 1).
  void heading(int level, const std::string& text);
  /// A paragraph; with `label`, "label: text" with the label in bold.
  void paragraph(const std::string& text, Tone tone = Tone::plain, const std::string& label = "");
  void list(const std::vector<std::string>& items);
  void table(const Table& table);
  /// A picture in a file beside the report; HTML inlines `svg` when it is given.
  void figure(const std::string& file, const std::string& caption, const std::string& svg = "");
  /// The data files behind what comes before ("Data: a, b"): code in Markdown, links in HTML.
  void files(const std::vector<std::string>& names);

  std::string markdown() const;
  /// A whole page, `style` its CSS.
  std::string html(const std::string& style) const;

 private:
  enum class Kind { heading, paragraph, list, table, figure, files };
  struct Block {
    Kind kind = Kind::paragraph;
    int level = 2;
    std::string text, label, file, svg;
    Tone tone = Tone::plain;
    std::vector<std::string> items;
    Table table;
  };
  std::string title_;
  std::vector<Block> blocks_;
};

}  // namespace gearvib::io
