// The SVG line-plot writer on its own: linear axes, text escaping and the
// checks on series sizes (the log-log Allan plot is tested in allan_sink).
#include "svg_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace {

TEST(SvgPlot, LinearAxesEscapingAndSizeChecks) {
  svgplot::Plot p;
  p.title = "a < b & c";
  p.x.label = "t (s)";
  p.y.label = "x (m)";
  svgplot::Series s;
  s.name = "sin";
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(i * 0.1);
    s.y.push_back(std::sin(i * 0.1));
  }
  s.markers = false;
  p.series.push_back(s);
  const std::string svg = svgplot::render_svg(p);
  EXPECT_NE(svg.find("a &lt; b &amp; c"), std::string::npos);
  EXPECT_NE(svg.find(">-1</text>"), std::string::npos);  // 1-2-5 ticks on [-1, 1]
  EXPECT_NE(svg.find(">10</text>"), std::string::npos);
  EXPECT_EQ(svg.find("<circle"), std::string::npos);
  p.series[0].y.pop_back();
  EXPECT_THROW(svgplot::render_svg(p), std::invalid_argument);
}

}  // namespace
