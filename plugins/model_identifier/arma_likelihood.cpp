#include "arma_likelihood.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace model_identifier {
namespace {

constexpr int kMaxState = kMaxArmaOrder + 1;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxState, kMaxState>;

// Companion transition (phi in the first column, ones on the superdiagonal)
// and selection vector of Harvey's ARMA form; unused entries are zero.
struct System {
  int r = 1;
  double phi[kMaxState] = {};
  double sel[kMaxState] = {};
};

System make_system(std::span<const double> phi, std::span<const double> theta) {
  System s;
  s.r = std::max<int>(static_cast<int>(phi.size()), static_cast<int>(theta.size()) + 1);
  for (std::size_t i = 0; i < phi.size(); ++i) s.phi[i] = phi[i];
  s.sel[0] = 1.0;
  for (std::size_t i = 0; i < theta.size(); ++i) s.sel[i + 1] = theta[i];
  return s;
}

// Unconditional state covariance: vec(P) = (I - T (x) T)^-1 vec(R R').
Mat stationary_covariance(const System& s) {
  const int r = s.r;
  Mat t = Mat::Zero(r, r);
  for (int i = 0; i < r; ++i) {
    t(i, 0) = s.phi[i];
    if (i + 1 < r) t(i, i + 1) = 1.0;
  }
  const int m = r * r;
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd b(m);
  for (int j = 0; j < r; ++j) {
    for (int i = 0; i < r; ++i) {
      b[j * r + i] = s.sel[i] * s.sel[j];
      for (int l = 0; l < r; ++l) {
        for (int k = 0; k < r; ++k) a(j * r + i, l * r + k) -= t(i, k) * t(j, l);
      }
    }
  }
  const Eigen::VectorXd v = a.partialPivLu().solve(b);
  Mat p(r, r);
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < r; ++i) p(i, j) = 0.5 * (v[j * r + i] + v[i * r + j]);
  return p;
}

struct Sums {
  double syy = 0;   // sum v_y^2 / F
  double sy1 = 0;   // sum v_y v_1 / F   (v_1: innovations of a series of ones)
  double s11 = 0;   // sum v_1^2 / F
  double logf = 0;  // sum log F
};

// Steady-state part: gain K and F are fixed, so each sample costs O(r).
template <int R>
void steady_loop(const System& s, const double* gain, double inv_f, std::span<const double> y,
                 std::size_t t0, double shift, bool ones, double* ay_io, double* a1_io, Sums& sums,
                 double* raw) {
  double ay[R], a1[R], phi[R], k[R];
  for (int i = 0; i < R; ++i) ay[i] = ay_io[i], a1[i] = a1_io[i], phi[i] = s.phi[i], k[i] = gain[i];
  double syy = 0, sy1 = 0, s11 = 0;
  const std::size_t n = y.size();
  for (std::size_t t = t0; t < n; ++t) {
    const double vy = y[t] - shift - ay[0];
    syy += vy * vy;
    if (raw) raw[t] = vy;
    const double a0 = ay[0];
    for (int i = 0; i + 1 < R; ++i) ay[i] = phi[i] * a0 + ay[i + 1] + k[i] * vy;
    ay[R - 1] = phi[R - 1] * a0 + k[R - 1] * vy;
    if (ones) {
      const double v1 = 1.0 - a1[0];
      sy1 += vy * v1;
      s11 += v1 * v1;
      const double b0 = a1[0];
      for (int i = 0; i + 1 < R; ++i) a1[i] = phi[i] * b0 + a1[i + 1] + k[i] * v1;
      a1[R - 1] = phi[R - 1] * b0 + k[R - 1] * v1;
    }
  }
  sums.syy += syy * inv_f;
  sums.sy1 += sy1 * inv_f;
  sums.s11 += s11 * inv_f;
}

// Sum of log F_t: one log per step for the first steps (as before, so
// models whose covariance converges fast give the same bits), then one log
// per block of products. F_t >= 1 (P_t >= R R', R_0 = 1), so a product of
// a block never underflows; it is flushed before it could overflow.
// Riccati steps before the Chandrasekhar recursions take over (models that
// converge sooner, pure AR among them, are computed as before, bit for bit).
constexpr std::size_t kRiccatiSteps = 64;

struct LogSum {
  static constexpr std::size_t kExactSteps = kRiccatiSteps;
  double sum = 0, product = 1;
  int pending = 0;
  void add(std::size_t t, double f) {
    if (t < kExactSteps) {
      sum += std::log(f);
      return;
    }
    product *= f;
    if (++pending == 16 || product > 1e150) flush();
  }
  void flush() {
    if (pending > 0) sum += std::log(product);
    product = 1, pending = 0;
  }
};

// Runs the filter (sigma^2 = 1) on y - shift, and on a series of ones when
// `ones` (for the GLS mean). Stores innovations and F_t when asked.
// R: the state dimension, fixed so the covariance step (the cost of the
// transient, which on near-non-invertible models lasts the whole record)
// is unrolled; the arithmetic is the same, in the same order, for every R.
template <int R>
Sums run_filter_fixed(const System& s, std::span<const double> y, double shift, bool ones,
                      double* raw, double* fvals) {
  constexpr int r = R;
  double p[R][R], w[R][R], tw[R][R];
  {
    const Mat p0 = stationary_covariance(s);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < r; ++j) p[i][j] = p0(i, j);
  }
  double phi[R], sel[R];
  for (int i = 0; i < r; ++i) phi[i] = s.phi[i], sel[i] = s.sel[i];
  double ay[kMaxState] = {}, a1[kMaxState] = {}, k[kMaxState], m[R];
  // Chandrasekhar factors of the covariance increment, P_{t+1} - P_t =
  // M_t W_t W_t' (rank one: P_1 - P_0 = -L_0 L_0' / F_0 for the stationary
  // P_0), kept alongside the Riccati steps for the switch below:
  //   M_t = M_{t-1} + M_{t-1}^2 W_{t-1,0}^2 / F_{t-1},  W_t = T W_{t-1} - K_t W_{t-1,0}.
  double wv[R], mm = 0, f_prev = 0;
  Sums sums;
  LogSum logf;
  const std::size_t n = y.size();
  std::size_t t = 0;
  // The measurement update at a step with innovation variance f, shared by
  // the Riccati and the Chandrasekhar steps; `by_f` divides by f the way
  // each step does (a division, or a product with 1/f), so the arithmetic
  // of each stays what it was.
  const auto update = [&](std::size_t step, double f, auto by_f) {
    const double vy = y[step] - shift - ay[0];
    sums.syy += by_f(vy * vy);
    logf.add(step, f);
    if (raw) raw[step] = vy;
    if (fvals) fvals[step] = f;
    const double a0 = ay[0];
    for (int i = 0; i < r; ++i) ay[i] = phi[i] * a0 + (i + 1 < r ? ay[i + 1] : 0.0) + k[i] * vy;
    if (ones) {
      const double v1 = 1.0 - a1[0];
      sums.sy1 += by_f(vy * v1);
      sums.s11 += by_f(v1 * v1);
      const double b0 = a1[0];
      for (int i = 0; i < r; ++i) a1[i] = phi[i] * b0 + (i + 1 < r ? a1[i + 1] : 0.0) + k[i] * v1;
    }
  };
  bool steady = false;
  while (t < n && !steady && t < kRiccatiSteps) {
    const double f = p[0][0];
    for (int i = 0; i < r; ++i) m[i] = p[i][0];
    for (int i = 0; i < r; ++i) k[i] = (phi[i] * m[0] + (i + 1 < r ? m[i + 1] : 0.0)) / f;
    if (t == 0) {
      for (int i = 0; i < r; ++i) wv[i] = k[i] * f;
      mm = -1.0 / f;
    } else {
      const double w0 = wv[0];
      mm += mm * mm * w0 * w0 / f_prev;
      for (int i = 0; i < r; ++i) wv[i] = phi[i] * w0 + (i + 1 < r ? wv[i + 1] : 0.0) - k[i] * w0;
    }
    f_prev = f;
    update(t, f, [f](double x) { return x / f; });
    // P <- T (P - m m' / F) T' + R R'
    for (int j = 0; j < r; ++j)
      for (int i = 0; i < r; ++i) w[i][j] = p[i][j] - m[i] * m[j] / f;
    for (int j = 0; j < r; ++j)
      for (int i = 0; i < r; ++i) tw[i][j] = phi[i] * w[0][j] + (i + 1 < r ? w[i + 1][j] : 0.0);
    double change = 0, scale = 1.0;
    for (int j = 0; j < r; ++j) {
      for (int i = 0; i < r; ++i) {
        const double v = tw[i][0] * phi[j] + (j + 1 < r ? tw[i][j + 1] : 0.0) + sel[i] * sel[j];
        change = std::max(change, std::abs(v - p[i][j]));
        scale = std::max(scale, std::abs(v));
        p[i][j] = v;
      }
    }
    ++t;
    steady = change <= 1e-15 * scale;
  }
  double f_steady = 0;
  if (steady) {
    f_steady = p[0][0];
    for (int i = 0; i < r; ++i)
      k[i] = (phi[i] * p[0][0] + (i + 1 < r ? p[i + 1][0] : 0.0)) / f_steady;
  } else if (t < n) {
    // Not converged after kRiccatiSteps (an MA root near the unit circle,
    // where convergence is geometric at |root|^-2 and can outlast the
    // record): the Chandrasekhar recursions carry F_t and K_t on in O(r)
    // per step instead of the O(r^2) Riccati step.
    double inv_f_prev = 1.0 / f_prev;
    for (; t < n; ++t) {
      const double w0 = wv[0], mw0 = mm * w0;
      const double f = f_prev + mw0 * w0;
      const double inv_f = 1.0 / f;
      double tw0[R];
      for (int i = 0; i < r; ++i) tw0[i] = phi[i] * w0 + (i + 1 < r ? wv[i + 1] : 0.0);
      for (int i = 0; i < r; ++i) k[i] = (k[i] * f_prev + tw0[i] * mw0) * inv_f;
      mm += mw0 * mw0 * inv_f_prev;  // no division on the step-to-step chain
      double w_max = 0;
      for (int i = 0; i < r; ++i) {
        wv[i] = tw0[i] - k[i] * w0;
        w_max = std::max(w_max, std::abs(wv[i]));
      }
      f_prev = f;
      inv_f_prev = inv_f;
      update(t, f, [inv_f](double x) { return x * inv_f; });
      // The next increment of P is M W W': below rounding, the gain is steady.
      if (std::abs(mm) * w_max * w_max <= 1e-15 * std::max(1.0, f)) {
        ++t;
        steady = true;
        break;
      }
    }
    if (steady) {  // the next step's F and K, which the steady loop keeps
      const double w0 = wv[0], mw0 = mm * w0;
      f_steady = f_prev + mw0 * w0;
      for (int i = 0; i < r; ++i) {
        const double tw0 = phi[i] * w0 + (i + 1 < r ? wv[i + 1] : 0.0);
        k[i] = (k[i] * f_prev + tw0 * mw0) / f_steady;
      }
    }
  }
  logf.flush();
  sums.logf = logf.sum;
  if (t < n) {
    const double f = f_steady;
    sums.logf += static_cast<double>(n - t) * std::log(f);
    if (fvals) std::fill(fvals + t, fvals + n, f);
    steady_loop<R>(s, k, 1.0 / f, y, t, shift, ones, ay, a1, sums, raw);
  }
  return sums;
}

using FilterFn = Sums (*)(const System&, std::span<const double>, double, bool, double*, double*);

template <int... Rs>
constexpr auto make_filter_table(std::integer_sequence<int, Rs...>) {
  return std::array<FilterFn, sizeof...(Rs)>{&run_filter_fixed<Rs + 1>...};
}
constexpr auto kFilter = make_filter_table(std::make_integer_sequence<int, kMaxState>{});

Sums run_filter(const System& s, std::span<const double> y, double shift, bool ones, double* raw,
                double* fvals) {
  return kFilter[s.r - 1](s, y, shift, ones, raw, fvals);
}

void check_orders(std::span<const double> phi, std::span<const double> theta, int p, int q) {
  if (static_cast<int>(phi.size()) != p || static_cast<int>(theta.size()) != q) {
    throw std::invalid_argument("ArmaLikelihood: expected " + std::to_string(p) + " AR and " +
                                std::to_string(q) + " MA coefficients");
  }
}

const double kLog2Pi = std::log(2.0 * std::numbers::pi);

}  // namespace

ArmaLikelihood::ArmaLikelihood(std::span<const double> y, int p, int q, bool constant)
    : y_(y), p_(p), q_(q), constant_(constant) {
  if (p < 0 || q < 0 || p > kMaxArmaOrder || q > kMaxArmaOrder) {
    throw std::invalid_argument("ArmaLikelihood: orders must be in [0, " +
                                std::to_string(kMaxArmaOrder) + "]");
  }
  if (y.empty()) throw std::invalid_argument("ArmaLikelihood: empty series");
}

ArmaLikelihood::Profile ArmaLikelihood::profile(std::span<const double> phi,
                                                std::span<const double> theta) const {
  check_orders(phi, theta, p_, q_);
  const System s = make_system(phi, theta);
  const double n = static_cast<double>(y_.size());
  // Shift by the sample mean first: the GLS correction is then small and
  // the sums do not cancel for series far from zero (e.g. 9.8 m/s^2).
  double ybar = 0;
  if (constant_) {
    for (double v : y_) ybar += v;
    ybar /= n;
  }
  const Sums sums = run_filter(s, y_, ybar, constant_, nullptr, nullptr);
  Profile out;
  double ssq = sums.syy;
  if (constant_) {
    const double delta = sums.sy1 / sums.s11;
    out.mean = ybar + delta;
    ssq = sums.syy - delta * sums.sy1;
  }
  out.sigma2 = ssq / n;
  out.llf = -0.5 * n * (kLog2Pi + 1.0 + std::log(out.sigma2)) - 0.5 * sums.logf;
  return out;
}

double ArmaLikelihood::loglike(std::span<const double> phi, std::span<const double> theta,
                               double mean, double sigma2) const {
  check_orders(phi, theta, p_, q_);
  const Sums sums = run_filter(make_system(phi, theta), y_, mean, false, nullptr, nullptr);
  const double n = static_cast<double>(y_.size());
  return -0.5 * (n * kLog2Pi + n * std::log(sigma2) + sums.logf + sums.syy / sigma2);
}

void ArmaLikelihood::residuals(std::span<const double> phi, std::span<const double> theta,
                               double mean, double sigma2, std::vector<double>& raw,
                               std::vector<double>& standardized) const {
  check_orders(phi, theta, p_, q_);
  raw.assign(y_.size(), 0.0);
  standardized.assign(y_.size(), 0.0);
  run_filter(make_system(phi, theta), y_, mean, false, raw.data(), standardized.data());
  for (std::size_t t = 0; t < raw.size(); ++t)
    standardized[t] = raw[t] / std::sqrt(sigma2 * standardized[t]);
}

}  // namespace model_identifier
