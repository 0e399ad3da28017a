#pragma once
/// \file
/// One table, written as CSV, Markdown or HTML from the same cells.

#include <string>
#include <vector>

namespace gearvib::io {

/// Rows of text cells under a header. A cell is written as it is: numbers are formatted by the
/// caller (CSV cells that are numbers must hold only the number, no unit).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> highlight;  ///< per row (may be shorter): a failure, marked in HTML (class "bad", red)
  std::vector<bool> note;       ///< per row (may be shorter): a difference to read, not a failure (class "note", amber)

  /// RFC 4180 CSV: a header line, then one line per row, fields quoted where needed.
  std::string csv() const;
  /// A GitHub-flavoured Markdown table.
  std::string markdown() const;
  /// An HTML <table>, every cell escaped.
  std::string html() const;
};

}  // namespace gearvib::io
