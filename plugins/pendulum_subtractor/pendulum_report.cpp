#include "pendulum_report.hpp"

#include <array>
#include <numbers>
#include <string>

namespace pendulum {

nlohmann::json report_json(const FitResult& fit, const std::string& unit) {
  // x0 and offset are in the stream's unit, the others in their own.
  const std::string stream_unit = unit.empty() ? "stream unit (none declared)" : unit;
  const std::array<std::string, kParamCount> units = {stream_unit, "1/s", "rad/s", "rad",
                                                      stream_unit};
  nlohmann::json params = nlohmann::json::object();
  for (int i = 0; i < kParamCount; ++i) {
    const auto u = static_cast<std::size_t>(i);
    params[kParamNames[u]] = {{"value", fit.params[u]},
                              {"std_error", fit.std_error[u]},
                              {"fitted", fit.fitted[u]},
                              {"unit", units[u]}};
  }
  const InitialEstimates& in = fit.initial;
  nlohmann::json initial = {
      {"mean", in.mean},
      {"noise_sigma", in.noise_sigma},
      {"zero_crossings", in.crossings},
      {"omega_from_crossings", in.omega_crossings},
      {"omega_from_spectral_peak", in.omega_spectral},
      {"spectral_peak_snr", in.spectral_snr},
      {"x0_from_first_peak_at_window_start", in.x0_first_peak},
      {"alpha_from_envelope", in.alpha_envelope},
      {"envelope_log_rms", in.envelope_log_rms},
      {"envelope_peaks", in.envelope_peaks},
  };
  nlohmann::json start = nlohmann::json::object();
  for (int i = 0; i < kParamCount; ++i)
    start[kParamNames[static_cast<std::size_t>(i)]] = in.start[static_cast<std::size_t>(i)];
  initial["least_squares_start"] = start;

  return {
      {"model", "x(t) = x0 exp(-alpha t) cos(omega t + phase) + offset, t = index / rate"},
      {"parameters", params},
      {"period_s", 2 * std::numbers::pi / fit.params[kOmega]},
      {"frequency_hz", fit.params[kOmega] / (2 * std::numbers::pi)},
      {"x0_at_window_start", fit.x0_at_window_start},
      {"residual_rms", fit.residual_rms},
      {"r_squared", fit.r_squared},
      {"window",
       {{"start_s", fit.window_start_s},
        {"duration_s", fit.window_duration_s},
        {"samples", fit.samples},
        {"periods", fit.periods_in_window}}},
      {"convergence",
       {{"converged", fit.converged},
        {"iterations", fit.iterations},
        {"stop_reason", fit.stop_reason}}},
      {"initial_estimates", initial},
      {"warnings", fit.warnings},
      {"quality", fit.warnings.empty() ? "good" : "see warnings"},
      {"note",
       "standard errors are s^2 (J'J)^-1, which assumes white residuals; "
       "a drifting (correlated) residual makes them optimistic"},
  };
}

}  // namespace pendulum
