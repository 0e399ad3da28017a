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
  std::string end_label = {};  ///< written at the curve's last point, in its colour (a line named on the plot)
};

/// A vertical dashed line at `x` (a natural frequency, an operating speed), `label` at its top.
struct Mark {
  double x = 0.0;
  std::string label;
};

/// A line plot with labelled axes; `log_y` plots log10 of positive values (others dropped).
std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, bool log_y);

/// Axes and marks of a line plot. The legend's margin is as wide as its longest label.
struct PlotOptions {
  bool log_x = false, log_y = false;  ///< log10 axes (non-positive values dropped)
  bool markers = false;               ///< a dot at every point
  std::vector<Mark> marks;            ///< vertical lines inside the x range; a label too close to the last is left out
  std::string marks_legend;           ///< the legend's entry for the marks (none when empty)
  std::size_t legend_chars = 0;       ///< the legend is at least as wide as a label this long (stacked plots align)
};
std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series, const PlotOptions& options);
/// What a bar chart marks besides its bars.
struct BarChartOptions {
  std::vector<double> reference_lines;  ///< dashed horizontal lines (tolerances)
  std::vector<bool> highlight;          ///< bars drawn red
  /// |value| beyond it: the axis ends there, and the bar is cut by a white break with its value
  /// written at its end (one outlier does not flatten a ±3 % band)
  std::optional<double> clip;
};
/// A bar chart of `values` with a category label under each bar. A value that is not finite (a
/// mode without partner) is a cross on the zero line (red when flagged), not a gap. A bar is at
/// most 60 px wide (a chart of few bars is narrower), and the picture widens until the last
/// rotated label fits.
std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const BarChartOptions& options);
std::string bar_chart_svg(const std::string& title, const std::string& y_label,
                          const std::vector<std::string>& labels, const Eigen::VectorXd& values,
                          const std::vector<double>& reference_lines, const std::vector<bool>& highlight = {});
/// What a heat map shows besides its colours.
struct HeatMapOptions {
  /// The colour scale fixed to (lo, hi), e.g. (0, 1) for MAC, so that its ends are ticks; values
  /// outside take the end colours. None: the values' own range.
  std::optional<std::pair<double, double>> range;
  bool cell_values = false;  ///< each cell's value written in it (two decimals), where cells are at least 30 × 14 px
  std::vector<std::pair<int, int>> marks;  ///< cells (row, column) outlined in red: the chosen pairs
};
/// A heat map of `values` (rows along y, columns along x) over the uniform grid `x` × `y`, with
/// a colour bar labelled `value_label`. Each cell is centred on its grid value, so a tick stands
/// at the middle of its cell.
std::string heat_map_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::string& value_label, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                         const Eigen::MatrixXd& values, const HeatMapOptions& options = {});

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
