#include "ar_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ar_kalman {

std::vector<double> autocovariance(std::span<const double> values, std::size_t n,
                                   std::size_t stride, std::size_t offset, std::size_t max_lag) {
  if (n == 0 || offset + (n - 1) * stride >= values.size()) {
    throw std::invalid_argument("autocovariance: range outside the data");
  }
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += values[offset + i * stride];
  mean /= static_cast<double>(n);
  std::vector<double> c(max_lag + 1, 0.0);
  for (std::size_t h = 0; h <= max_lag && h < n; ++h) {
    double s = 0;
    for (std::size_t i = h; i < n; ++i) {
      s += (values[offset + i * stride] - mean) * (values[offset + (i - h) * stride] - mean);
    }
    c[h] = s / static_cast<double>(n);
  }
  return c;
}

bool is_stationary(std::span<const double> phi) {
  const Eigen::Index p = static_cast<Eigen::Index>(phi.size());
  if (p == 0) return true;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index j = 0; j < p; ++j) companion(0, j) = phi[static_cast<std::size_t>(j)];
  for (Eigen::Index i = 1; i < p; ++i) companion(i, i - 1) = 1.0;
  const Eigen::VectorXcd roots = companion.eigenvalues();
  for (Eigen::Index i = 0; i < p; ++i) {
    if (std::abs(roots(i)) >= 1.0 - 1e-12) return false;
  }
  return true;
}

std::vector<double> unit_ar_autocovariance(std::span<const double> phi, std::size_t max_lag) {
  if (!is_stationary(phi)) {
    throw std::invalid_argument(
        "AR coefficients are not stationary (a root of the companion "
        "matrix has modulus >= 1)");
  }
  const std::size_t p = phi.size();
  // Yule-Walker equations for g(0..p): g(h) - sum_i phi_i g(|h - i|) = [h == 0].
  const Eigen::Index m = static_cast<Eigen::Index>(p + 1);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
  b(0) = 1.0;
  for (std::size_t h = 0; h <= p; ++h) {
    for (std::size_t i = 1; i <= p; ++i) {
      const std::size_t lag = h > i ? h - i : i - h;
      a(static_cast<Eigen::Index>(h), static_cast<Eigen::Index>(lag)) -= phi[i - 1];
    }
  }
  const Eigen::VectorXd g0 = a.fullPivLu().solve(b);
  std::vector<double> g(std::max(max_lag, p) + 1, 0.0);
  for (std::size_t h = 0; h <= p; ++h) g[h] = g0(static_cast<Eigen::Index>(h));
  for (std::size_t h = p + 1; h < g.size(); ++h) {
    for (std::size_t i = 1; i <= p; ++i) g[h] += phi[i - 1] * g[h - i];
  }
  g.resize(max_lag + 1);
  return g;
}

namespace {
std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

namespace {
void require_samples(std::size_t n, std::size_t p) {
  if (n < 10 * (p + 2)) {
    throw std::runtime_error("cannot estimate the Kalman model from " + std::to_string(n) +
                             " samples (need at least " + std::to_string(10 * (p + 2)) +
                             "); give phi, q and r");
  }
}
}  // namespace

Estimate estimate(std::vector<double> phi, double q, double r, std::span<const double> values,
                  std::size_t n, std::size_t stride, std::size_t offset) {
  const std::size_t p = phi.empty() ? 1 : phi.size();
  require_samples(n, p);
  return estimate_from_autocovariance(std::move(phi), q, r,
                                      autocovariance(values, n, stride, offset, p + 1), n);
}

Estimate estimate_from_autocovariance(std::vector<double> phi, double q, double r,
                                      std::vector<double> autocov, std::size_t n) {
  Estimate e;
  e.samples = n;
  const bool need_phi = phi.empty();
  const std::size_t p = need_phi ? 1 : phi.size();
  require_samples(n, p);
  if (autocov.size() < p + 2) {
    throw std::invalid_argument("estimate: autocovariances up to lag p + 1 are needed");
  }
  e.autocov = std::move(autocov);
  const auto& c = e.autocov;
  if (!(c[0] > 0.0)) {
    throw std::runtime_error("the data are constant (variance 0); give q and r");
  }
  // A lag-h sample autocorrelation of white noise has standard error ~1/sqrt(n).
  const double noise_floor = 2.0 / std::sqrt(static_cast<double>(n));
  if (need_phi) {
    if (std::abs(c[1]) / c[0] < noise_floor) {
      throw std::runtime_error(
          "phi cannot be estimated: the lag-1 autocorrelation " + fmt(c[1] / c[0]) +
          " is within the white-noise band +-" + fmt(noise_floor) +
          " (the data look white: x and v cannot be told apart); give phi, q and r");
    }
    const double phi1 = c[2] / c[1];
    if (!(std::abs(phi1) < 1.0)) {
      throw std::runtime_error("estimated phi = c(2)/c(1) = " + fmt(phi1) +
                               " is not in (-1, 1): the data do not fit AR(1) + white noise; "
                               "give phi");
    }
    phi = {phi1};
    e.phi_estimated = true;
  }
  const bool need_q = q < 0.0, need_r = r < 0.0;
  if (need_q || need_r) {
    std::vector<double> g;
    try {
      g = unit_ar_autocovariance(phi, p);
    } catch (const std::invalid_argument& err) {
      throw std::runtime_error(std::string("q/r cannot be estimated: ") + err.what() +
                               "; give q and r");
    }
    if (need_q && need_r) {
      double num = 0, den = 0;
      for (std::size_t h = 1; h <= p; ++h) {
        num += c[h] * g[h];
        den += g[h] * g[h];
      }
      if (den < 1e-12) {
        throw std::runtime_error("q and r cannot be separated: with phi = " + fmt(phi[0]) +
                                 (p > 1 ? ", ..." : "") +
                                 " the AR part is white (no autocovariance at lags >= 1); "
                                 "give q and r");
      }
      q = num / den;
      if (!(q > 0.0)) {
        throw std::runtime_error("estimated q = " + fmt(q) +
                                 " <= 0: the data's lag autocovariances have the opposite sign "
                                 "of the AR model's; give q and r");
      }
      r = c[0] - q * g[0];
      e.q_relative_se = c[0] / (q * std::sqrt(static_cast<double>(n) * den));
    } else if (need_q) {
      q = (c[0] - r) / g[0];
      if (!(q > 0.0)) {
        throw std::runtime_error("estimated q = (c(0) - r) / g(0) = " + fmt(q) +
                                 " <= 0: r is at least the data variance " + fmt(c[0]) +
                                 "; give q");
      }
    } else {
      r = c[0] - q * g[0];
    }
    if (r < 0.0) {
      e.note = "estimated r = " + fmt(r) +
               " < 0 (the AR part explains more than the data "
               "variance); using r = 0: the filter passes z through";
      r = 0.0;
    }
  }
  e.model = {phi, q, r};
  e.q_estimated = need_q;
  e.r_estimated = need_r;
  return e;
}

Estimate estimate_white_state(double q, double r, std::span<const double> c, std::size_t n) {
  Estimate e;
  e.samples = n;
  e.autocov.assign(c.begin(), c.end());
  if (c.empty() || !(c[0] > 0.0)) {
    throw std::runtime_error("the data are constant (variance 0); give q and r");
  }
  e.q_estimated = q < 0.0;
  e.r_estimated = r < 0.0;
  if (q < 0.0 && r < 0.0) {
    q = c[0];
    r = 0.0;
    e.note = "AR(0) (white state): q + r = c(0) = " + fmt(c[0]) +
             " is all white data say, q and r are not identifiable; assuming r = 0, so the "
             "filter passes z through; give q and r to choose the gain q / (q + r)";
  } else if (q < 0.0) {
    q = c[0] - r;
    if (q < 0.0) {
      e.note = "estimated q = c(0) - r = " + fmt(q) + " < 0 (r is above the data variance " +
               fmt(c[0]) + "); using q = 0: the filter output is 0";
      q = 0.0;
    }
  } else if (r < 0.0) {
    r = c[0] - q;
    if (r < 0.0) {
      e.note = "estimated r = c(0) - q = " + fmt(r) + " < 0 (q is above the data variance " +
               fmt(c[0]) + "); using r = 0: the filter passes z through";
      r = 0.0;
    }
  }
  e.model = {{}, q, r};
  return e;
}

}  // namespace ar_kalman
