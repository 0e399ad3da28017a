#pragma once
/// \file
/// Self-contained SVG plots: line plots (linear or log y) and heat maps with a colour bar.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gearvib/core/table.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::io {

/// One curve of a line plot.
struct Series {
  std::string label;  ///< legend text; empty: no legend entry
  Eigen::VectorXd x, y;
  int colour = -1;     ///< palette index (10 colours); −1: the series' position
  bool dashed = false;
  bool line = true;    ///< false: markers only
  bool square = false; ///< square markers instead of dots
};

/// A line plot with labelled axes; `log_y` plots log10 of positive values (others dropped).
std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, bool log_y);

/// Axes and marks of a line plot.
struct PlotOptions {
  bool log_x = false, log_y = false;  ///< log10 axes (non-positive values dropped)
  bool markers = false;               ///< a dot at every point
};
std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, const PlotOptions& options);
/// A bar chart of `values` with a category label under each bar, dashed horizontal
/// `reference_lines` (tolerances), and the bars flagged in `highlight` in red. A value that is
/// not finite (a mode without partner) is a cross on the zero line (red when flagged), not a gap.
std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const std::vector<double>& reference_lines, const std::vector<bool>& highlight = {});
/// A heat map of `values` (rows along y, columns along x) over the grid `x` × `y`, with a
/// colour bar labelled `value_label`.
std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values);
/// The same with the colour scale fixed to `range` (lo, hi), e.g. (0, 1) for MAC, so that its
/// ends are ticks; values outside take the end colours.
std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values, const std::optional<std::pair<double, double>>& range);

/// Pictures of this file (each a whole SVG) one above the other as one SVG, e.g. one plot per
/// unit where one axis must not mix N and m/s².
std::string stack_svg(const std::vector<std::string>& pictures);

/// Curves on a common x as one table: the x column, then one column per series (its label),
/// every value in shortest round-trip form. Throws std::invalid_argument when a series has
/// another length than `x`.
Table series_table(const std::string& x_column, const Eigen::VectorXd& x, const std::vector<Series>& series);
/// A matrix as a table under `columns` (one per matrix column), shortest round-trip values.
Table matrix_table(const std::vector<std::string>& columns, const Eigen::MatrixXd& values);

}  // namespace gearvib::io
