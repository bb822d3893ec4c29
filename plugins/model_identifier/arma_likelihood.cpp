#include "arma_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "arma_filter.hpp"
#include "arma_tangent_filter.hpp"
#include "dual.hpp"

namespace model_identifier {
namespace {

using arma_filter::make_system;
using arma_filter::Sums;
using arma_filter::System;

Sums run_filter(const System& s, std::span<const double> y, double shift, bool ones, double* raw,
                double* fvals) {
  Sums sums;
  arma_filter::run_filters(&s, 1, y, shift, ones, &sums, raw, fvals);
  return sums;
}

void check_orders(std::span<const double> phi, std::span<const double> theta, int p, int q) {
  if (static_cast<int>(phi.size()) != p || static_cast<int>(theta.size()) != q) {
    throw std::invalid_argument("ArmaLikelihood: expected " + std::to_string(p) + " AR and " +
                                std::to_string(q) + " MA coefficients");
  }
}

const double kLog2Pi = std::log(2.0 * std::numbers::pi);

// The filter's sums to the profile: the GLS mean (with a constant, shifted
// back by ybar) and sigma^2 concentrated out. S is double, or Dual for
// profile_gradient, which carries the derivatives through the same steps.
template <class S>
void concentrate(const arma_filter::SumsOf<S>& sums, double n, double ybar, bool constant,
                 double& mean, S& sigma2, S& llf) {
  using std::log;
  S ssq = sums.syy;
  mean = 0;
  if (constant) {
    const S delta = sums.sy1 / sums.s11;
    mean = ybar + value(delta);
    ssq = sums.syy - delta * sums.sy1;
  }
  sigma2 = ssq / n;
  llf = -0.5 * n * (kLog2Pi + 1.0 + log(sigma2)) - 0.5 * sums.logf;
}

}  // namespace

ArmaLikelihood::ArmaLikelihood(std::span<const double> y, int p, int q, bool constant)
    : y_(y), p_(p), q_(q), constant_(constant) {
  if (p < 0 || q < 0 || p > kMaxArmaOrder || q > kMaxArmaOrder) {
    throw std::invalid_argument("ArmaLikelihood: orders must be in [0, " +
                                std::to_string(kMaxArmaOrder) + "]");
  }
  if (y.empty()) throw std::invalid_argument("ArmaLikelihood: empty series");
  // Every profile shifts by the sample mean first: the GLS correction is
  // then small and the sums do not cancel for series far from zero (e.g.
  // 9.8 m/s^2). Once here, not a pass over the record per evaluation.
  if (constant_) {
    for (double v : y_) ybar_ += v;
    ybar_ /= static_cast<double>(y_.size());
  }
}

ArmaLikelihood::Profile ArmaLikelihood::profile(std::span<const double> phi,
                                                std::span<const double> theta) const {
  Profile out;
  profiles(phi, theta, std::span<Profile>(&out, 1));
  return out;
}

void ArmaLikelihood::profiles(std::span<const double> phis, std::span<const double> thetas,
                              std::span<Profile> out, std::span<const double> noises) const {
  const std::size_t count = out.size();
  if (phis.size() != count * static_cast<std::size_t>(p_) ||
      thetas.size() != count * static_cast<std::size_t>(q_)) {
    throw std::invalid_argument("ArmaLikelihood: expected " + std::to_string(count) + " x " +
                                std::to_string(p_) + " AR and " + std::to_string(count) + " x " +
                                std::to_string(q_) + " MA coefficients");
  }
  if (!noises.empty() && noises.size() != count) {
    throw std::invalid_argument("ArmaLikelihood: expected " + std::to_string(count) +
                                " measurement noise variances");
  }
  const double n = static_cast<double>(y_.size());
  const double ybar = ybar_;
  for (std::size_t first = 0; first < count; first += arma_filter::kMaxLanes) {
    const int lanes =
        static_cast<int>(std::min<std::size_t>(arma_filter::kMaxLanes, count - first));
    System systems[arma_filter::kMaxLanes];
    Sums sums[arma_filter::kMaxLanes];
    for (int l = 0; l < lanes; ++l) {
      const std::size_t point = first + static_cast<std::size_t>(l);
      systems[l] = make_system(phis.subspan(point * p_, p_), thetas.subspan(point * q_, q_));
      if (!noises.empty()) systems[l].noise = noises[point];
    }
    arma_filter::run_filters(systems, lanes, y_, ybar, constant_, sums);
    for (int l = 0; l < lanes; ++l) {
      Profile& profile = out[first + static_cast<std::size_t>(l)];
      concentrate(sums[l], n, ybar, constant_, profile.mean, profile.sigma2, profile.llf);
    }
  }
}

ArmaLikelihood::Profile ArmaLikelihood::profile_gradient(std::span<const double> phi,
                                                         std::span<const double> theta,
                                                         std::span<const double> dphi,
                                                         std::span<const double> dtheta, int k,
                                                         std::span<double> gradient) const {
  check_orders(phi, theta, p_, q_);
  const std::size_t kk = static_cast<std::size_t>(k);
  if (k < 0 || k > kTangents || dphi.size() != phi.size() * kk ||
      dtheta.size() != theta.size() * kk || gradient.size() != kk) {
    throw std::invalid_argument("ArmaLikelihood::profile_gradient: at most " +
                                std::to_string(kTangents) + " parameters, with a " +
                                std::to_string(p_) + " x k and a " + std::to_string(q_) +
                                " x k Jacobian and k gradient entries");
  }
  arma_filter::TangentSystem s;
  s.r = std::max(p_, q_ + 1);
  for (int i = 0; i < p_; ++i) {
    s.phi[i] = Dual(phi[i]);
    for (int j = 0; j < k; ++j) s.phi[i].d[j] = dphi[i * kk + j];
  }
  s.sel[0] = Dual(1.0);
  for (int i = 0; i < q_; ++i) {
    s.sel[i + 1] = Dual(theta[i]);
    for (int j = 0; j < k; ++j) s.sel[i + 1].d[j] = dtheta[i * kk + j];
  }
  const arma_filter::SumsOf<Dual> sums = arma_filter::run_tangent_filter(s, y_, ybar_, constant_);
  Profile out;
  Dual sigma2, llf;
  concentrate(sums, static_cast<double>(y_.size()), ybar_, constant_, out.mean, sigma2, llf);
  out.sigma2 = sigma2.v;
  out.llf = llf.v;
  for (std::size_t j = 0; j < kk; ++j) gradient[j] = llf.d[j];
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
