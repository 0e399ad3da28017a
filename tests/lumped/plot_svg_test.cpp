// The SVG plots: legend entries, line styles, markers, log axes, escaping, marks and clipping.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gearvib/lumped/plot_svg.hpp"

namespace gearvib::test {
namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

io::Series series(const std::string& label, std::initializer_list<double> x, std::initializer_list<double> y) {
  io::Series s;
  s.label = label;
  s.x = Eigen::Map<const Eigen::VectorXd>(x.begin(), static_cast<Eigen::Index>(x.size()));
  s.y = Eigen::Map<const Eigen::VectorXd>(y.begin(), static_cast<Eigen::Index>(y.size()));
  return s;
}

TEST(PlotSvg, LabelledSeriesGetALegendEntryInTheirColourAndStyle) {
  io::Series solid = series("P2 <fine>", {1.0, 10.0}, {1e-2, 1e-3});
  solid.colour = 3;
  io::Series dashed = series("", {1.0, 10.0}, {2e-2, 2e-3});
  dashed.colour = 3;
  dashed.dashed = true;
  io::Series squares = series("lumped", {1e-4}, {5e-3});
  squares.line = false;
  squares.square = true;
  io::PlotOptions o;
  o.log_x = o.log_y = true;
  const std::string svg = io::line_plot_svg("t", "x", "y", {solid, dashed, squares}, o);
  // Two legend texts, each once, escaped; the unlabelled series has none (no empty text).
  EXPECT_EQ(count(svg, ">P2 &lt;fine&gt;</text>"), 1);
  EXPECT_EQ(count(svg, ">lumped</text>"), 1);
  EXPECT_EQ(count(svg, "></text>"), 0);
  EXPECT_EQ(count(svg, "stroke=\"#ff7f0e\""), 3);   // palette 3: two polylines and one legend line
  EXPECT_EQ(count(svg, "stroke-dasharray"), 1);     // the dashed polyline (no legend entry)
  EXPECT_EQ(count(svg, "<polyline"), 2);           // the marker-only series draws no line
  EXPECT_EQ(count(svg, "<rect x="), 3);  // the plot frame, the square marker and its legend square
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(PlotSvg, LogAxesDropNonPositiveValues) {
  io::PlotOptions o;
  o.log_x = o.log_y = true;
  o.markers = true;
  const std::string svg = io::line_plot_svg("t", "x", "y", {series("s", {1.0, 0.0, 10.0, 100.0}, {1.0, 1.0, -1.0, 0.1})}, o);
  EXPECT_EQ(count(svg, "<circle"), 2);  // (0, 1) and (10, −1) are dropped
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(PlotSvg, ALongTitleIsCentredOnThePictureAndShrunkToFit) {
  const std::string title(300, 'T');
  const std::string svg = io::line_plot_svg(title, "x", "y", {series("a", {1.0, 2.0}, {1.0, 2.0})}, false);
  EXPECT_NE(svg.find("<text x=\"550\" y=\"28\" text-anchor=\"middle\" font-size=\"8\">"), std::string::npos) << svg.substr(0, 400);
  const std::string short_title = io::line_plot_svg("short", "x", "y", {series("a", {1.0, 2.0}, {1.0, 2.0})}, false);
  EXPECT_NE(short_title.find("font-size=\"16\">short</text>"), std::string::npos);
}

TEST(PlotSvg, AZeroBarIsSeenAndTakesItsHighlight) {
  Eigen::VectorXd values(3);
  values << 1.0, 0.0, 0.5;
  const std::string svg = io::bar_chart_svg("COMAC", "COMAC", {"a", "b", "c"}, values, {0.8}, {false, true, true});
  // three bars, the zero one 3 px high and red like the other flagged one
  EXPECT_EQ(count(svg, "\" fill=\"#d62728\"/>"), 2);
  EXPECT_EQ(count(svg, "height=\"3\" fill=\"#d62728\""), 1);
  // many long labels stand upright in a deeper picture instead of overlapping
  std::vector<std::string> labels(100, "pinion3.theta_z");  // 9.8 px a bar
  const std::string many = io::bar_chart_svg("t", "y", labels, Eigen::VectorXd::Ones(100), io::BarChartOptions{});
  EXPECT_EQ(count(many, "rotate(90)"), 100);
  EXPECT_EQ(many.find("height=\"520\""), std::string::npos);
}

TEST(PlotSvg, AHeatMapWithAFixedRangeTicksBothEnds) {
  Eigen::VectorXd x(2), y(2);
  x << 1, 2;
  y << 1, 2;
  Eigen::MatrixXd v(2, 2);
  v << 0.05, 0.9, 0.1, 0.97;
  io::HeatMapOptions options;
  options.range = std::make_pair(0.0, 1.0);
  const std::string svg = io::heat_map_svg("MAC", "FE mode", "lumped mode", "weighted MAC", x, y, v, options);
  EXPECT_NE(svg.find(">0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  // the colour bar's label sits beside its ticks, not at the picture's edge
  const std::size_t at = svg.find(") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">weighted MAC");
  ASSERT_NE(at, std::string::npos);
  const double label_x = std::stod(svg.substr(svg.rfind("translate(", at) + 10));
  EXPECT_LT(label_x, 1040.0);
}

/// The x of every `<text x="..."` whose text is `label`.
double text_x(const std::string& svg, const std::string& label) {
  const std::size_t at = svg.find(">" + label + "</text>");
  if (at == std::string::npos) return NAN;
  const std::size_t x = svg.rfind("<text x=\"", at);
  return std::stod(svg.substr(x + 9));
}

TEST(PlotSvg, AHeatMapCentresEachCellOnItsTickWritesItsValueAndOutlinesTheMarks) {
  // 14 FE modes 6..19 against 3 lumped modes: cell i spans [90 + i w/14, 90 + (i + 1) w/14]
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(14, 6, 19), y(3);
  y << 6, 7, 8;
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(3, 14);
  v(0, 0) = 0.97, v(1, 1) = 0.91, v(2, 9) = 0.5;
  io::HeatMapOptions o;
  o.range = std::make_pair(0.0, 1.0);
  o.cell_values = true;
  o.marks = {{0, 0}, {1, 1}, {2, 9}};
  const std::string svg = io::heat_map_svg("MAC", "FE mode", "lumped mode", "weighted MAC", x, y, v, o);
  const double w = 1100 - 90 - 170, cell = w / 14;
  for (int i = 0; i < 14; ++i)  // a tick for every mode, at the middle of its cell
    EXPECT_NEAR(text_x(svg, std::to_string(6 + i)), 90 + (i + 0.5) * cell, 0.01) << "mode " << 6 + i;
  EXPECT_EQ(count(svg, "class=\"cell\""), 42);
  EXPECT_NE(svg.find("fill=\"black\">0.97</text>"), std::string::npos);  // dark text on the light end
  EXPECT_NE(svg.find("fill=\"white\">0.00</text>"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"mark\""), 3);
  EXPECT_EQ(count(svg, "stroke=\"#ddd\""), 0);  // no grid lines across the values
  // a map of 361 columns draws 100 and writes no values in cells 8 px wide
  const std::string fine = io::heat_map_svg("t", "x", "y", "v", Eigen::VectorXd::LinSpaced(361, 0, 360), y,
                                            Eigen::MatrixXd::Random(3, 361), o);
  EXPECT_EQ(count(fine, "class=\"cell\""), 0);
}

TEST(PlotSvg, TickLabelsKeepTheDigitsThatTellThemApart) {
  Eigen::VectorXd x(2), y(2);
  x << 0, 360;
  y << 0, 1;
  Eigen::MatrixXd v(2, 2);
  v << 22.4918, 22.4920, 22.4924, 22.4926;
  const std::string svg = io::heat_map_svg("t", "x", "y", "f1 (Hz)", x, y, v);
  EXPECT_NE(svg.find(">22.4922</text>"), std::string::npos);
  EXPECT_NE(svg.find(">22.4924</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">22.49</text>"), std::string::npos);
  const std::string line = io::line_plot_svg("t", "x", "y", {series("a", {0.0, 360.0}, {1.0, 2.0})}, false);
  EXPECT_NE(line.find(">300</text>"), std::string::npos);  // not 3e+02
}

TEST(PlotSvg, ABarBeyondTheClipIsBrokenWithItsValueAndFewBarsMakeANarrowPicture) {
  Eigen::VectorXd values(3);
  values << 1.2, 120.0, -45.0;
  io::BarChartOptions o;
  o.reference_lines = {3.0, -3.0};
  o.highlight = {false, true, true};
  o.clip = 30.0;
  const std::string svg = io::bar_chart_svg("delta f", "delta f (%)", {"6 (22 Hz)", "7 (152 Hz)", "8 (1062 Hz)"}, values, o);
  EXPECT_EQ(count(svg, "class=\"break\""), 2);
  EXPECT_NE(svg.find(">+120</text>"), std::string::npos);
  EXPECT_NE(svg.find(">-45</text>"), std::string::npos);
  EXPECT_NE(svg.find("width=\"480\""), std::string::npos) << svg.substr(0, 200);  // three 60 px bars, not 980 px
  // the axis ends just beyond the clip (30): ticks of 20, none of 40 or more
  EXPECT_NE(svg.find(">20</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">40</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">100</text>"), std::string::npos);
  // the last rotated label fits: the picture widens for it
  std::vector<std::string> labels(40, "FE 43 (6739 Hz) unpaired");
  const std::string wide = io::bar_chart_svg("t", "y", labels, Eigen::VectorXd::Ones(40), io::BarChartOptions{});
  const double width = std::stod(wide.substr(wide.find("width=\"") + 7));
  const std::size_t last = wide.rfind("<text transform=\"translate(");
  const double x = std::stod(wide.substr(last + 27));
  EXPECT_LE(x + 0.5 * 0.56 * 10 * labels.back().size(), width) << "the last label runs off the picture";
}

TEST(PlotSvg, MarksAndEndLabelsSitInsideTheLinePlotAndTheLegendIsAsWideAsItsLabels) {
  io::Series rising = series("mesh 1, 1 x f_m", {0.0, 100.0}, {0.0, 50.0});
  rising.end_label = "m1 1x";
  io::PlotOptions o;
  o.marks = {{40.0, "operating speed 40 rpm"}, {41.0, "too close"}, {500.0, "outside"}};
  o.marks_legend = "operating speed";
  const std::string svg = io::line_plot_svg("t", "x", "y", {rising}, o);
  EXPECT_EQ(count(svg, "class=\"mark\""), 2);       // 500 lies outside the x range
  EXPECT_NE(svg.find(">operating speed 40 rpm</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">too close</text>"), std::string::npos);  // 1 px from the last label
  EXPECT_NE(svg.find("text-anchor=\"end\" font-size=\"11\" fill=\"#1f77b4\">m1 1x</text>"), std::string::npos);
  // the legend's margin fits "mesh 1, 1 x f_m" (15 characters), not the old 440 px
  const std::size_t frame = svg.find("<rect x=\"90\" y=\"50\" width=\"");
  ASSERT_NE(frame, std::string::npos);
  EXPECT_GT(std::stod(svg.substr(frame + 27)), 1100 - 90 - 200);
}

TEST(PlotSvg, StackedPlotsAddTheirHeights) {
  const std::string a = io::line_plot_svg("a", "x", "N", {series("f", {1.0, 2.0}, {1.0, 2.0})}, false);
  const std::string stacked = io::stack_svg({a, a});
  EXPECT_NE(stacked.find("width=\"1100\" height=\"1040\""), std::string::npos) << stacked.substr(0, 200);
  EXPECT_EQ(count(stacked, "<svg"), 3);
  EXPECT_NE(stacked.find("translate(0,520)"), std::string::npos);
}

}  // namespace
}  // namespace gearvib::test
