#pragma once
// Result files of the Allan sink: allan.json, allan.csv and the plot
// description behind allan.svg, built from the curves of labelled streams.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "allan_curve.hpp"
#include "allan_summary.hpp"
#include "noise_fit.hpp"
#include "svg_plot.hpp"

namespace allan {

inline constexpr double kStandardGravity = 9.80665;  // m/s^2, CGPM 1901

struct StreamResult {
  std::string label;
  std::string unit;  // as the stream declares it; "" when unknown
  Curve curve;
  NoiseSummary summary;  // the read-outs: minimum, -1/2 line at 1 s, +1/2 line at 3 s
  NoiseFit fit;          // the IEEE 952 / 1293 model fitted over the whole curve
};

// Converts an acceleration in `unit` to mg: m/s^2 (also "m/s2", "m s^-2",
// "m/s**2"), g, mg, ug. nullopt for any other unit (e.g. rad/s).
std::optional<double> to_mg(double value, const std::string& unit, double g);

nlohmann::ordered_json stream_json(const StreamResult& r, double g);
nlohmann::ordered_json report_json(const std::vector<StreamResult>& results, double g,
                                   const std::string& title);
// One row per (stream, tau): label,unit,tau_s,m,terms,adev,adev_lo,adev_hi,edf
std::string report_csv(const std::vector<StreamResult>& results);
// Log-log plot: one curve per stream with its error bars, minima ringed.
svgplot::Plot report_plot(const std::vector<StreamResult>& results, double g,
                          const std::string& title);

}  // namespace allan
