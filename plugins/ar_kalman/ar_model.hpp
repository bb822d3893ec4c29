#pragma once
// The AR(p)-plus-measurement-noise model of ar_kalman, and how its variances
// are estimated from data when they are not given.
//
//   x_k = phi_1 x_{k-1} + ... + phi_p x_{k-p} + w_k,   w ~ N(0, q)
//   z_k = x_k + v_k,                                   v ~ N(0, r)
//
// Estimation ("autocovariance method", a method of moments): with g(h) the
// autocovariance of the AR(p)
// for unit innovation variance, the sample autocovariances c(h) of z obey
//   c(h) = q g(h)        for h >= 1   (the white v only adds to lag 0)
//   c(0) = q g(0) + r
// so  q = sum_{h=1..p} c(h) g(h) / sum_{h=1..p} g(h)^2  (least squares over
// lags 1..p; for p = 1 this is q = (1 - phi^2) c(1) / phi) and r = c(0) - q g(0).
// When phi is not known either (p = 1 only): c(2) / c(1) = phi.
//
// p = 0 (AR(0), a white state: x_k = w_k) is a valid model, for instance
// ARMA(0,0) from model_identifier on white data. Then z is white with
// variance q + r = c(0), and nothing in the data separates q from r; see
// estimate_white_state().
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace ar_kalman {

struct ArModel {
  std::vector<double> phi;  // phi_1 .. phi_p, p >= 0 (empty: AR(0), a white state)
  double q = 0.0;           // process (innovation) variance
  double r = 0.0;           // measurement variance
};

// Sample autocovariances c(0..max_lag) of values[offset + i * stride], i < n,
// about their mean (divisor n, as statsmodels' acovf).
std::vector<double> autocovariance(std::span<const double> values, std::size_t n,
                                   std::size_t stride, std::size_t offset, std::size_t max_lag);

// Autocovariances g(0..max_lag) of the AR(p) with unit innovation variance.
// Throws std::invalid_argument when phi is not stationary (a companion root
// on or outside the unit circle).
std::vector<double> unit_ar_autocovariance(std::span<const double> phi, std::size_t max_lag);

bool is_stationary(std::span<const double> phi);

// What estimate() used and found, for the log and kalman.json.
struct Estimate {
  ArModel model;
  bool phi_estimated = false;
  bool q_estimated = false;
  bool r_estimated = false;
  std::vector<double> autocov;  // c(0..) of the data used
  std::size_t samples = 0;
  std::string note;  // what was clamped or assumed, empty when nothing
  // Approximate relative standard error of q when q and r were both
  // estimated: se(c(h)) ~ c(0)/sqrt(n) (white approximation) propagated
  // through the least-squares formula, = c(0) / (q sqrt(n sum g(h)^2)).
  // For AR(1) this is ~ 1 / (sqrt(n) * lag-1 autocorrelation): with phi = 0.03
  // and two minutes at 100 Hz about 30 %. 0 when not computed.
  double q_relative_se = 0.0;
};

// Completes `known` from the data: phi (empty = estimate, p = 1 only), q and
// r (< 0 = estimate). Throws std::runtime_error with the reason when the data
// cannot identify what is asked (too few samples, no correlation at lag 1,
// estimated |phi| >= 1, estimated q <= 0).
Estimate estimate(std::vector<double> phi, double q, double r, std::span<const double> values,
                  std::size_t n, std::size_t stride = 1, std::size_t offset = 0);

// The same from autocovariances c(0..) already computed from n samples
// (c must reach lag p + 1), so a later model can reuse one pass over the data.
Estimate estimate_from_autocovariance(std::vector<double> phi, double q, double r,
                                      std::vector<double> c, std::size_t n);

// AR(0): completes q and r (< 0 = estimate) from c(0) of n samples.
// Both unknown: q + r = c(0) is all the data say; r = 0 is assumed (the
// filter passes z through, the choice that keeps the data) and said in
// `note`. One unknown: the other is c(0) minus the known one, clamped at 0
// (said in `note`). Throws std::runtime_error for constant data.
Estimate estimate_white_state(double q, double r, std::span<const double> c, std::size_t n);

}  // namespace ar_kalman
