#pragma once
// A small, dependency-free SVG line-plot writer: linear or log10 axes,
// several series with optional error bars and point markers, annotated
// points, title, axis labels, legend. Draws allan.svg (allan_sink) and the
// pendulum time plots (pendulum_plot), hence nothing specific to either.
#include <limits>
#include <string>
#include <vector>

namespace svgplot {

enum class Scale { kLinear, kLog10 };

struct Axis {
  std::string label;
  Scale scale = Scale::kLinear;
  // NaN = from the data. Log axes are widened to whole decades, linear
  // axes to the nearest 1-2-5 tick.
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

struct Series {
  std::string name;  // legend text; empty = not in the legend
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_lo;  // error bars: empty, or one per point
  std::vector<double> y_hi;
  std::string color;  // CSS colour; empty = next of the palette
  bool line = true;
  bool markers = true;
  double line_width = 1.8;
  bool dashed = false;
};

// A point drawn as a ring with a text label beside it (e.g. a minimum).
struct Annotation {
  double x = 0.0;
  double y = 0.0;
  std::string text;
  std::string color = "#000000";
};

struct Plot {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<Annotation> annotations;
  int width = 900;
  int height = 620;
};

// The SVG document. Points that cannot be shown (NaN, or <= 0 on a log
// axis) are skipped and break the line; throws std::invalid_argument when
// a series' x and y (or error-bar) sizes differ.
std::string render_svg(const Plot& plot);

}  // namespace svgplot
