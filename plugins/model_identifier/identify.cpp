#include "identify.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "ar_noise_model.hpp"
#include "arma_likelihood.hpp"

namespace model_identifier {

std::size_t minimum_samples(int max_p, int max_q) {
  return static_cast<std::size_t>(std::max(50, 10 * (max_p + max_q + 2)));
}

// AR(1) state plus white measurement noise,
//   x_k = phi x_{k-1} + w_k,  z_k = x_k + v_k,  var w = q, var v = r,
// is an ARMA(1,1): (1 - phi L) z_k = w_k + v_k - phi v_{k-1} =: u_k, whose
// autocovariances are gamma_u(0) = q + r (1 + phi^2), gamma_u(1) = -phi r.
// The fitted ARMA(1,1) u_k = e_k + theta e_{k-1} has gamma_u(0) =
// sigma2 (1 + theta^2), gamma_u(1) = sigma2 theta. Equating:
//   r = -sigma2 theta / phi,   q = sigma2 (1 + theta^2) - r (1 + phi^2).
// Valid when phi != 0, r >= 0 (theta and phi of opposite sign) and q >= 0.
bool arma11_noise_split(double phi, double theta, double sigma2, NoiseSplit& out) {
  if (std::abs(phi) < 1e-12) return false;
  const double r = -sigma2 * theta / phi;
  const double q = sigma2 * (1.0 + theta * theta) - r * (1.0 + phi * phi);
  if (!(r >= 0) || !(q >= 0)) return false;
  out.source = "arma11";
  out.phi = phi;
  out.identifiable = true;
  out.process_variance = q;
  out.measurement_variance = r;
  return true;
}

std::size_t choose_best(std::span<const double> x, std::span<const ArmaFit> candidates,
                        Criterion criterion, std::vector<double>& standardized,
                        std::vector<std::string>& notes) {
  std::vector<ArmaFit> left(candidates.begin(), candidates.end());
  std::vector<std::size_t> index(candidates.size());
  for (std::size_t i = 0; i < index.size(); ++i) index[i] = i;
  while (!left.empty()) {
    const std::size_t at = best_fit(left, criterion);
    const ArmaFit& fit = left[at];
    std::vector<double> raw;
    ArmaLikelihood(x, fit.p, fit.q, fit.constant)
        .residuals(fit.ar, fit.ma, fit.mean, fit.sigma2, raw, standardized);
    const auto bad = std::find_if(standardized.begin(), standardized.end(),
                                  [](double v) { return !std::isfinite(v); });
    if (bad == standardized.end()) return index[at];
    notes.push_back("ARMA(" + std::to_string(fit.p) + "," + std::to_string(fit.q) + ") trend " +
                    std::string(fit.trend()) + " not chosen: its residual at sample " +
                    std::to_string(bad - standardized.begin()) +
                    " is not finite at its optimum (llf " + std::to_string(fit.llf) +
                    "), a likelihood the filter did not compute to precision");
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(at));
    index.erase(index.begin() + static_cast<std::ptrdiff_t>(at));
  }
  throw std::invalid_argument("no ARMA candidate has finite residuals at its optimum");
}

Identification identify(std::span<const double> x_in, const IdentifyOptions& options) {
  if (options.max_p < 0 || options.max_q < 0 || options.max_p > kMaxArmaOrder ||
      options.max_q > kMaxArmaOrder) {
    throw std::invalid_argument("identify: max_p and max_q must be in [0, " +
                                std::to_string(kMaxArmaOrder) + "]");
  }
  if (!options.fit_with_constant && !options.fit_without_constant) {
    throw std::invalid_argument("identify: no trend selected for the ARMA candidates");
  }
  const std::size_t n = x_in.size();
  const std::size_t needed = minimum_samples(options.max_p, options.max_q);
  if (n < needed) {
    throw std::invalid_argument("identify: " + std::to_string(n) + " samples, but ARMA(" +
                                std::to_string(options.max_p) + "," +
                                std::to_string(options.max_q) + ") candidates need at least " +
                                std::to_string(needed));
  }
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x_in[i])) {
      throw std::invalid_argument("identify: sample " + std::to_string(i) + " is " +
                                  (std::isnan(x_in[i]) ? "NaN" : "infinite"));
    }
    sum += x_in[i];
  }
  const auto [lo, hi] = std::minmax_element(x_in.begin(), x_in.end());
  if (!(*hi > *lo)) throw std::invalid_argument("identify: the series is constant");

  Identification out;
  out.n = n;
  out.mean = sum / static_cast<double>(n);
  out.centered = options.center;
  std::vector<double> x(x_in.begin(), x_in.end());
  if (options.center)
    for (double& v : x) v -= out.mean;

  // The unit-root tests and the correlogram on a thread of their own,
  // beside the ARMA grid (which reads none of them): on 12,000 samples the
  // three regressions take ~0.1 s of one core, which the grid's searches
  // leave idle for about as long near their end. A failed test stops the
  // grid and is what identify() throws, as if it had run first.
  std::exception_ptr tests_failed;
  std::atomic<bool> tests_stopped{false};
  const int lags = std::min(options.acf_lags, static_cast<int>(n / 2) - 1);
  std::jthread tests([&] {
    try {
      for (AdfRegression regression :
           {AdfRegression::kNone, AdfRegression::kConstant, AdfRegression::kConstantTrend}) {
        AdfOptions adf;
        adf.regression = regression;
        adf.autolag = options.adf_autolag;
        adf.maxlag = options.adf_maxlag;
        out.adf.push_back(adf_test(x, adf));
      }
      out.acf = acf(x, lags);
      out.pacf = pacf(x, lags, options.pacf_method);
    } catch (...) {
      tests_failed = std::current_exception();
      tests_stopped = true;
    }
  });
  out.band = 1.96 / std::sqrt(static_cast<double>(n));

  std::vector<bool> trend_flags;
  if (options.fit_without_constant) trend_flags.push_back(false);
  if (options.fit_with_constant) trend_flags.push_back(true);
  const bool trends[2] = {trend_flags[0], trend_flags.back()};
  const StopCheck stop = [&] { return tests_stopped || (options.stop && options.stop()); };
  try {
    out.candidates =
        fit_arma_grid(x, options.max_p, options.max_q,
                      std::span<const bool>(trends, trend_flags.size()), options.restarts, stop);
  } catch (...) {
    tests.join();
    if (tests_failed) std::rethrow_exception(tests_failed);
    throw;
  }
  tests.join();
  if (tests_failed) std::rethrow_exception(tests_failed);
  std::vector<double> standardized;
  out.best = choose_best(x, out.candidates, options.criterion, standardized, out.notes);

  // Study's least-squares AR(1): regression of a_{i+1} on a_i, a centered.
  double num = 0, den = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = x[i] - (options.center ? 0.0 : out.mean);
    const double b = x[i + 1] - (options.center ? 0.0 : out.mean);
    num += a * b;
    den += a * a;
  }
  out.ar1_ls = num / den;

  const ArmaFit& best = out.candidates[out.best];
  // statsmodels test_serial_correlation("ljungbox") default: min(10, n/5)
  // lags, no degrees-of-freedom adjustment.
  out.ljung_box = ljung_box(standardized, std::min<int>(10, static_cast<int>(n / 5)), 0);

  // Noise split: for a best model with an AR part, AR(p) + measurement
  // noise by exact likelihood on the centered window (what the Kalman
  // filter runs on); else the ARMA(1,1) candidate of the best model's trend
  // read as AR(1) + noise, or, without a valid reading, all of the
  // innovation variance as process noise (r = 0).
  if (best.p >= 1 && best.p <= kMaxArNoiseOrder) {
    std::vector<double> z(x.begin(), x.end());
    if (!options.center)
      for (double& v : z) v -= out.mean;
    const ArNoiseFit fit = fit_ar_noise(z, best.p);
    out.noise.source = "ar_noise_ml";
    out.noise.state_ar = fit.phi;
    out.noise.phi = fit.phi.empty() ? 0.0 : fit.phi[0];
    out.noise.process_variance = fit.q;
    out.noise.measurement_variance = fit.r;
    out.noise.llf = fit.llf;
    out.noise.std_errors = fit.std_errors;
    out.noise.identifiable = fit.identifiable;
    out.noise.note = fit.note;
    return out;
  }
  bool split = false;
  for (const ArmaFit& fit : out.candidates) {
    if (fit.p == 1 && fit.q == 1 && fit.constant == best.constant)
      split = arma11_noise_split(fit.ar[0], fit.ma[0], fit.sigma2, out.noise);
  }
  if (!split) {
    out.noise.source = "innovations";
    out.noise.phi = best.ar.empty() ? 0.0 : best.ar[0];
    out.noise.process_variance = best.sigma2;
    out.noise.measurement_variance = 0.0;
  }
  return out;
}

}  // namespace model_identifier
