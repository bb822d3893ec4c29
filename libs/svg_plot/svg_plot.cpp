#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace svgplot {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c",
                                    "#ff7f0e", "#9467bd", "#8c564b"};

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

bool usable(double v, Scale s) { return std::isfinite(v) && (s == Scale::kLinear || v > 0.0); }

// Maps data values of one axis to pixels.
struct Mapper {
  Scale scale;
  double lo, hi;  // data range (log10 of it for log axes)
  double p0, p1;  // pixel range
  double operator()(double v) const {
    const double t = scale == Scale::kLog10 ? std::log10(v) : v;
    return p0 + (t - lo) / (hi - lo) * (p1 - p0);
  }
};

double nice_step(double span) {
  const double raw = span / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= f * mag) return f * mag;
  }
  return 10.0 * mag;
}

// Range of an axis in mapper units (log10 for log axes), widened for ticks.
void axis_range(const Axis& axis, double data_lo, double data_hi, double& lo, double& hi) {
  if (axis.scale == Scale::kLog10) {
    lo = std::isnan(axis.min) ? std::floor(std::log10(data_lo)) : std::log10(axis.min);
    hi = std::isnan(axis.max) ? std::ceil(std::log10(data_hi)) : std::log10(axis.max);
    if (hi <= lo) hi = lo + 1.0;
  } else {
    lo = std::isnan(axis.min) ? data_lo : axis.min;
    hi = std::isnan(axis.max) ? data_hi : axis.max;
    if (hi <= lo) {
      const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
      lo -= pad;
      hi += pad;
    }
    const double step = nice_step(hi - lo);
    if (std::isnan(axis.min)) lo = std::floor(lo / step) * step;
    if (std::isnan(axis.max)) hi = std::ceil(hi / step) * step;
  }
}

struct Tick {
  double value;  // data value
  bool major;
  std::string label;  // plain part
  std::string power;  // superscript (log axes: the exponent)
};

std::vector<Tick> ticks(const Axis& axis, double lo, double hi) {
  std::vector<Tick> out;
  if (axis.scale == Scale::kLog10) {
    const int first = static_cast<int>(std::floor(lo + 1e-9));
    const int last = static_cast<int>(std::ceil(hi - 1e-9));
    const bool label_every = last - first <= 8;
    for (int e = first; e <= last; ++e) {
      const double base = std::pow(10.0, e);
      if (e >= lo - 1e-9 && e <= hi + 1e-9) {
        Tick t{base, true, "", ""};
        if (label_every || e % 2 == 0) {
          t.label = "10";
          t.power = std::to_string(e);
        }
        out.push_back(t);
      }
      for (int k = 2; k <= 9; ++k) {
        const double v = k * base;
        const double lv = std::log10(v);
        if (lv > lo + 1e-9 && lv < hi - 1e-9) out.push_back({v, false, "", ""});
      }
    }
  } else {
    const double step = nice_step(hi - lo);
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", std::abs(v) < step * 1e-9 ? 0.0 : v);
      out.push_back({v, true, buf, ""});
    }
  }
  return out;
}

void check_sizes(const Series& s) {
  const auto n = s.x.size();
  if (s.y.size() != n || (!s.y_lo.empty() && s.y_lo.size() != n) ||
      (!s.y_hi.empty() && s.y_hi.size() != n)) {
    throw std::invalid_argument("svg plot: series '" + s.name +
                                "' has x, y and error-bar arrays of different lengths");
  }
}

}  // namespace

std::string render_svg(const Plot& plot) {
  // Data ranges over everything drawable.
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  auto take_y = [&](double v) {
    if (usable(v, plot.y.scale)) {
      ylo = std::min(ylo, v);
      yhi = std::max(yhi, v);
    }
  };
  for (const auto& s : plot.series) {
    check_sizes(s);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!usable(s.x[i], plot.x.scale) || !usable(s.y[i], plot.y.scale)) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      take_y(s.y[i]);
      if (!s.y_lo.empty()) take_y(s.y_lo[i]);
      if (!s.y_hi.empty() && std::isfinite(s.y_hi[i])) take_y(s.y_hi[i]);
    }
  }
  for (const auto& a : plot.annotations) take_y(a.y);
  if (!(xlo <= xhi)) xlo = xhi = 1.0;
  if (!(ylo <= yhi)) ylo = yhi = 1.0;

  const double left = 92, right = 24, top = plot.title.empty() ? 24 : 52, bottom = 66;
  const double w = plot.width, h = plot.height;
  double xl, xh, yl, yh;
  axis_range(plot.x, xlo, xhi, xl, xh);
  axis_range(plot.y, ylo, yhi, yl, yh);
  const Mapper mx{plot.x.scale, xl, xh, left, w - right};
  const Mapper my{plot.y.scale, yl, yh, h - bottom, top};
  const double px0 = left, px1 = w - right, py0 = top, py1 = h - bottom;

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << plot.width << "\" height=\""
    << plot.height << "\" viewBox=\"0 0 " << plot.width << ' ' << plot.height
    << "\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\" font-size=\"13\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n"
    << "<defs><clipPath id=\"plotarea\"><rect x=\"" << num(px0) << "\" y=\"" << num(py0)
    << "\" width=\"" << num(px1 - px0) << "\" height=\"" << num(py1 - py0)
    << "\"/></clipPath></defs>\n";
  if (!plot.title.empty()) {
    o << "<text x=\"" << num((px0 + px1) / 2) << "\" y=\"30\" text-anchor=\"middle\" "
      << "font-size=\"17\" font-weight=\"bold\">" << escape(plot.title) << "</text>\n";
  }

  // Grid and ticks.
  auto label_text = [&](const Tick& t) {
    std::string s = escape(t.label);
    if (!t.power.empty()) s += "<tspan dy=\"-7\" font-size=\"10\">" + escape(t.power) + "</tspan>";
    return s;
  };
  for (const Tick& t : ticks(plot.x, xl, xh)) {
    const double x = mx(t.value);
    o << "<line x1=\"" << num(x) << "\" y1=\"" << num(py0) << "\" x2=\"" << num(x) << "\" y2=\""
      << num(py1) << "\" stroke=\"" << (t.major ? "#c8c8c8" : "#ececec") << "\"/>\n";
    o << "<line x1=\"" << num(x) << "\" y1=\"" << num(py1) << "\" x2=\"" << num(x) << "\" y2=\""
      << num(py1 + (t.major ? 6 : 3)) << "\" stroke=\"#000\"/>\n";
    if (!t.label.empty()) {
      o << "<text x=\"" << num(x) << "\" y=\"" << num(py1 + 22) << "\" text-anchor=\"middle\">"
        << label_text(t) << "</text>\n";
    }
  }
  for (const Tick& t : ticks(plot.y, yl, yh)) {
    const double y = my(t.value);
    o << "<line x1=\"" << num(px0) << "\" y1=\"" << num(y) << "\" x2=\"" << num(px1) << "\" y2=\""
      << num(y) << "\" stroke=\"" << (t.major ? "#c8c8c8" : "#ececec") << "\"/>\n";
    o << "<line x1=\"" << num(px0 - (t.major ? 6 : 3)) << "\" y1=\"" << num(y) << "\" x2=\""
      << num(px0) << "\" y2=\"" << num(y) << "\" stroke=\"#000\"/>\n";
    if (!t.label.empty()) {
      o << "<text x=\"" << num(px0 - 10) << "\" y=\"" << num(y + 4.5) << "\" text-anchor=\"end\">"
        << label_text(t) << "</text>\n";
    }
  }
  o << "<rect x=\"" << num(px0) << "\" y=\"" << num(py0) << "\" width=\"" << num(px1 - px0)
    << "\" height=\"" << num(py1 - py0) << "\" fill=\"none\" stroke=\"#000\"/>\n";
  o << "<text x=\"" << num((px0 + px1) / 2) << "\" y=\"" << num(h - 16)
    << "\" text-anchor=\"middle\" font-size=\"14\">" << escape(plot.x.label) << "</text>\n";
  o << "<text transform=\"translate(22 " << num((py0 + py1) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"14\">" << escape(plot.y.label)
    << "</text>\n";

  // Series, clipped to the plot area.
  o << "<g clip-path=\"url(#plotarea)\">\n";
  std::vector<std::string> colors;
  std::size_t palette_next = 0;
  for (const auto& s : plot.series) {
    const std::string color =
        s.color.empty() ? kPalette[palette_next++ % (sizeof kPalette / sizeof *kPalette)] : s.color;
    colors.push_back(color);
    auto ok = [&](std::size_t i) {
      return usable(s.x[i], plot.x.scale) && usable(s.y[i], plot.y.scale);
    };
    if (!s.y_lo.empty() || !s.y_hi.empty()) {
      o << "<g stroke=\"" << color << "\" stroke-width=\"1.1\" opacity=\"0.75\">\n";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!ok(i)) continue;
        const double x = mx(s.x[i]);
        const double lo = s.y_lo.empty() ? s.y[i] : s.y_lo[i];
        const double hi = s.y_hi.empty() ? s.y[i] : s.y_hi[i];
        // An unknown (0 or infinite) end runs to the frame edge.
        const double ya = usable(lo, plot.y.scale) ? my(lo) : py1 + 2;
        const double yb = std::isfinite(hi) && usable(hi, plot.y.scale) ? my(hi) : py0 - 2;
        o << "<line x1=\"" << num(x) << "\" y1=\"" << num(ya) << "\" x2=\"" << num(x) << "\" y2=\""
          << num(yb) << "\"/>";
        o << "<line x1=\"" << num(x - 3.5) << "\" y1=\"" << num(ya) << "\" x2=\"" << num(x + 3.5)
          << "\" y2=\"" << num(ya) << "\"/>";
        o << "<line x1=\"" << num(x - 3.5) << "\" y1=\"" << num(yb) << "\" x2=\"" << num(x + 3.5)
          << "\" y2=\"" << num(yb) << "\"/>\n";
      }
      o << "</g>\n";
    }
    if (s.line) {
      std::string d;
      bool pen_down = false;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!ok(i)) {
          pen_down = false;
          continue;
        }
        d += (pen_down ? " L" : " M") + num(mx(s.x[i])) + ' ' + num(my(s.y[i]));
        pen_down = true;
      }
      if (!d.empty()) {
        o << "<path d=\"" << d << "\" fill=\"none\" stroke=\"" << color << "\" stroke-width=\""
          << num(s.line_width) << "\" stroke-linejoin=\"round\""
          << (s.dashed ? " stroke-dasharray=\"7 5\"" : "") << "/>\n";
      }
    }
    if (s.markers) {
      o << "<g fill=\"" << color << "\">";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (ok(i)) {
          o << "<circle cx=\"" << num(mx(s.x[i])) << "\" cy=\"" << num(my(s.y[i]))
            << "\" r=\"3\"/>";
        }
      }
      o << "</g>\n";
    }
  }
  for (const auto& a : plot.annotations) {
    if (!usable(a.x, plot.x.scale) || !usable(a.y, plot.y.scale)) continue;
    const double x = mx(a.x), y = my(a.y);
    o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"7.5\" fill=\"none\" stroke=\""
      << a.color << "\" stroke-width=\"2.2\"/>\n";
    if (a.text.empty()) continue;
    // Label below the point, flipped left when it would leave the frame.
    const bool flip = x > px1 - 230;
    o << "<text x=\"" << num(flip ? x - 11 : x + 11) << "\" y=\"" << num(y + 22)
      << "\" text-anchor=\"" << (flip ? "end" : "start") << "\" fill=\"" << a.color
      << "\" font-size=\"12.5\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\">"
      << escape(a.text) << "</text>\n";
  }
  o << "</g>\n";

  // Legend, top right inside the frame.
  std::size_t named = 0;
  std::size_t longest = 0;
  for (const auto& s : plot.series) {
    if (!s.name.empty()) {
      ++named;
      longest = std::max(longest, s.name.size());
    }
  }
  if (named > 0) {
    const double lw = 46 + 7.2 * static_cast<double>(longest), lh = 10 + 20.0 * named;
    const double lx = px1 - lw - 10, ly = py0 + 10;
    o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly) << "\" width=\"" << num(lw)
      << "\" height=\"" << num(lh)
      << "\" fill=\"#ffffff\" fill-opacity=\"0.9\" stroke=\"#888\"/>\n";
    std::size_t row = 0;
    for (std::size_t k = 0; k < plot.series.size(); ++k) {
      const auto& s = plot.series[k];
      if (s.name.empty()) continue;
      const double y = ly + 15 + 20.0 * static_cast<double>(row++);
      o << "<line x1=\"" << num(lx + 8) << "\" y1=\"" << num(y) << "\" x2=\"" << num(lx + 32)
        << "\" y2=\"" << num(y) << "\" stroke=\"" << colors[k] << "\" stroke-width=\"2\""
        << (s.dashed ? " stroke-dasharray=\"5 3\"" : "") << "/>";
      if (s.markers) {
        o << "<circle cx=\"" << num(lx + 20) << "\" cy=\"" << num(y) << "\" r=\"3\" fill=\""
          << colors[k] << "\"/>";
      }
      o << "<text x=\"" << num(lx + 38) << "\" y=\"" << num(y + 4.5) << "\">" << escape(s.name)
        << "</text>\n";
    }
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace svgplot
