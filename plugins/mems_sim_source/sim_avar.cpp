#include "sim_avar.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mems_sim {

namespace {

double cluster(std::uint64_t m) {
  if (m == 0) throw std::invalid_argument("averaging factor m must be >= 1");
  return static_cast<double>(m);
}

// h(x) = 2x - 3 + 4 e^{-x} - e^{-2x} = sum_{p>=3} (-1)^p (4 - 2^p) x^p / p!,
// which starts at 2x^3/3: the series for small x, where the closed form
// would cancel, and the closed form where it cannot.
double h(double x) {
  if (x >= 0.5) return 2.0 * x - 3.0 + 4.0 * std::exp(-x) - std::exp(-2.0 * x);
  double sum = 0.0;
  double power = x * x / 2.0;  // x^p / p!, at p = 2
  double two_p = 4.0;
  for (int p = 3; p <= 30; ++p) {
    power *= x / p;
    two_p *= 2.0;
    sum += (p % 2 == 1 ? -1.0 : 1.0) * (4.0 - two_p) * power;
  }
  return sum;
}

// sinh(l) - l without the cancellation of the closed form for small l.
double sinh_minus_identity(double l) {
  if (l >= 0.5) return std::sinh(l) - l;
  double term = l, sum = 0.0;
  for (int p = 3; p <= 31; p += 2) {
    term *= l * l / ((p - 1) * p);
    sum += term;
  }
  return sum;
}

}  // namespace

double white_avar(double density, double sample_rate_hz, std::uint64_t m) {
  return density * density * sample_rate_hz / cluster(m);
}

double rate_random_walk_avar(double density, double sample_rate_hz, std::uint64_t m) {
  const double md = cluster(m);
  return density * density / sample_rate_hz * (2.0 * md * md + 1.0) / (6.0 * md);
}

double rate_ramp_avar(double rate, double sample_rate_hz, std::uint64_t m) {
  const double tau = cluster(m) / sample_rate_hz;
  return rate * rate * tau * tau / 2.0;
}

double gauss_markov_avar(const GaussMarkov& term, std::uint64_t m) {
  const double md = cluster(m);
  const double s2 = term.sigma * term.sigma;
  const double phi = term.phi;
  if (phi <= 0.0) {
    const double phi_m = std::pow(phi, md);
    const double u = 1.0 - phi;
    return s2 * (md * (1.0 + phi) / u - phi * (1.0 - phi_m) * (3.0 - phi_m) / (u * u)) / (md * md);
  }
  const double lambda = -std::log(phi);
  const double half = std::sinh(lambda / 2.0);
  return s2 * (2.0 * md * sinh_minus_identity(lambda) + h(md * lambda)) /
         (4.0 * md * md * half * half);
}

double gauss_markov_avar_continuous(double sigma, double correlation_time_s, double tau_s) {
  const double x = tau_s / correlation_time_s;
  return sigma * sigma * h(x) / (x * x);
}

double quantization_avar(double step, std::uint64_t m) { return step * step / (12.0 * cluster(m)); }

double flicker_floor_avar(double coefficient) {
  return coefficient * coefficient * 2.0 * std::numbers::ln2 / std::numbers::pi;
}

double bias_instability_bank_avar(double coefficient, const CorrelationBand& band,
                                  double sample_rate_hz, std::uint64_t m) {
  double sum = 0.0;
  for (const GaussMarkov& term : bias_instability_bank(coefficient, band, sample_rate_hz)) {
    sum += gauss_markov_avar(term, m);
  }
  return sum;
}

double channel_avar(const ChannelModel& model, double sample_rate_hz, std::uint64_t m) {
  double sum =
      white_avar(model.white_density, sample_rate_hz, m) + gauss_markov_avar(model.ar_drift, m);
  for (const GaussMarkov& term : model.bias_instability) sum += gauss_markov_avar(term, m);
  sum += bias_instability_bank_avar(model.bias_instability_coefficient, model.bias_instability_band,
                                    sample_rate_hz, m);
  sum += rate_random_walk_avar(model.rate_random_walk, sample_rate_hz, m) +
         rate_ramp_avar(model.rate_ramp, sample_rate_hz, m) +
         quantization_avar(model.quantization_step, m);
  return sum;
}

}  // namespace mems_sim
