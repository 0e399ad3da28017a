// The SVG line plot: legend entries, line styles, markers, log axes and escaping.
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
  const std::string many = io::bar_chart_svg("t", "y", labels, Eigen::VectorXd::Ones(100), {});
  EXPECT_EQ(count(many, "rotate(90)"), 100);
  EXPECT_EQ(many.find("height=\"520\""), std::string::npos);
}

TEST(PlotSvg, AHeatMapWithAFixedRangeTicksBothEnds) {
  Eigen::VectorXd x(2), y(2);
  x << 1, 2;
  y << 1, 2;
  Eigen::MatrixXd v(2, 2);
  v << 0.05, 0.9, 0.1, 0.97;
  const std::string svg = io::heat_map_svg("MAC", "FE mode", "lumped mode", "weighted MAC", x, y, v, std::make_pair(0.0, 1.0));
  EXPECT_NE(svg.find(">0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  // the colour bar's label sits beside its ticks, not at the picture's edge
  const std::size_t at = svg.find(") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">weighted MAC");
  ASSERT_NE(at, std::string::npos);
  const double label_x = std::stod(svg.substr(svg.rfind("translate(", at) + 10));
  EXPECT_LT(label_x, 1040.0);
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
