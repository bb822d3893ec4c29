#pragma once
// The pendulum figure: two stacked time plots in one SVG, (1) raw
// measurement, fitted model and filtered signal, (2) residual before and
// after the Kalman filter. Drawn with the shared SVG writer
// (libs/svg_plot). Also the error statistics against a known true motion.
#include <optional>
#include <string>
#include <vector>

namespace pendulum_plot {

struct Traces {
  double start_time_s = 0.0;  // time of sample 0 of every trace
  double sample_rate_hz = 0.0;
  std::string unit;
  std::vector<double> raw, model, filtered;         // panel 1 (any may be empty)
  std::vector<double> residual, residual_filtered;  // panel 2 (any may be empty)
};

// Series longer than max_points are thinned by a stride (plots only).
std::string render_figure(const Traces& traces, const std::string& title,
                          std::size_t max_points = 6000);

// RMS of (x - truth) over the common length, skipping NaN padding;
// nullopt when no sample pairs up.
std::optional<double> rms_error(const std::vector<double>& x, const std::vector<double>& truth);

}  // namespace pendulum_plot
