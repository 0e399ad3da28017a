// The SVG line plot: legend entries, line styles, markers, log axes and escaping.
#include <string>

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

}  // namespace
}  // namespace gearvib::test
