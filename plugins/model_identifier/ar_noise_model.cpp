#include "ar_noise_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "arma_likelihood.hpp"
#include "arma_transform.hpp"
#include "parallel_for.hpp"
#include "quasi_newton.hpp"

namespace model_identifier {
namespace {

constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

// Stationary covariance of the companion state: P = F P F' + Q, solved as
// (I - F (x) F) vec P = vec Q (at most 9 unknowns).
template <class Square>
Square stationary_covariance(const Square& f, double q) {
  const auto p = f.rows();
  const auto p2 = p * p;
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(p2, p2);
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index j = 0; j < p; ++j) {
      for (Eigen::Index k = 0; k < p; ++k) {
        for (Eigen::Index l = 0; l < p; ++l) a(i * p + j, k * p + l) -= f(i, k) * f(j, l);
      }
    }
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(p2);
  b(0) = q;
  const Eigen::VectorXd x = a.partialPivLu().solve(b);
  Square cov(p, p);
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index j = 0; j < p; ++j) cov(i, j) = x(i * p + j);
  }
  return 0.5 * (cov + cov.transpose());
}

double variance_of(std::span<const double> z) {
  double s = 0.0;
  for (double v : z) s += v * v;
  return s / static_cast<double>(z.size());
}

// A moment start: var(z) split into r = share * var and the state's
// variance; phi from the Yule-Walker equations of the state's
// autocovariances (those of z beyond lag 0), shrunk until stationary.
std::vector<double> moment_start(std::span<const double> z, int p, double share) {
  const std::size_t n = z.size();
  std::vector<double> gamma(static_cast<std::size_t>(p) + 1, 0.0);
  for (int k = 0; k <= p; ++k) {
    for (std::size_t t = static_cast<std::size_t>(k); t < n; ++t) gamma[k] += z[t] * z[t - k];
    gamma[k] /= static_cast<double>(n);
  }
  const double r = share * gamma[0];
  const double state0 = gamma[0] - r;
  Eigen::MatrixXd toeplitz(p, p);
  Eigen::VectorXd rhs(p);
  for (int i = 0; i < p; ++i) {
    rhs(i) = gamma[i + 1];
    for (int j = 0; j < p; ++j) toeplitz(i, j) = i == j ? state0 : gamma[std::abs(i - j)];
  }
  Eigen::VectorXd phi = toeplitz.partialPivLu().solve(rhs);
  std::vector<double> c(phi.data(), phi.data() + p);
  for (int tries = 0; tries < 200 && !is_stationary(c); ++tries) {
    for (double& v : c) v *= 0.9;
  }
  double q = state0;
  for (int k = 0; k < p; ++k) q -= c[k] * gamma[k + 1];
  if (!(q > 0.0)) q = 0.1 * state0;
  std::vector<double> x(static_cast<std::size_t>(p) + 2);
  if (!unconstrain_stationary(c, std::span<double>(x.data(), static_cast<std::size_t>(p)))) {
    for (int k = 0; k < p; ++k) x[k] = 0.0;
  }
  // Variances relative to var(z): the optimizer's steps and its bound then
  // mean the same on a record in g and one in m/s^2.
  x[p] = std::log(q / gamma[0]);
  x[p + 1] = std::log(r / gamma[0]);
  return x;
}

// The search runs on the likelihood profiled over q: the filter of the
// AR(p) state with unit innovation variance and measurement noise of
// variance h = r / q (ArmaLikelihood with measurement noise), q the mean
// square of the standardized innovations. Its parameters are u (phi in
// statsmodels' stationary transform) and log h: one fewer than (phi, q, r),
// and the probes of a gradient are filtered four at a time.
class ProfiledSearch {
 public:
  ProfiledSearch(std::span<const double> z, int p)
      : likelihood_(z, p, 0, false), n_(static_cast<double>(z.size())), p_(p) {}

  // From a moment start (u, log(q / var), log(r / var)).
  static std::vector<double> from_moments(std::vector<double> x) {
    const std::size_t p = x.size() - 2;
    x[p] = x[p + 1] - x[p];
    x.pop_back();
    return x;
  }

  double value(std::span<const double> x) {
    double out = 0;
    values(x, std::span<double>(&out, 1));
    return out;
  }

  void values(std::span<const double> points, std::span<double> out) {
    const std::size_t k = static_cast<std::size_t>(p_) + 1, count = out.size();
    phis_.resize(count * static_cast<std::size_t>(p_));
    noises_.resize(count);
    profiles_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::span<const double> x = points.subspan(i * k, k);
      constrain_stationary(x.first(static_cast<std::size_t>(p_)),
                           std::span<double>(phis_).subspan(i * p_, p_));
      noises_[i] = std::exp(x[p_]);
    }
    likelihood_.profiles(phis_, {}, profiles_, noises_);
    for (std::size_t i = 0; i < count; ++i) out[i] = -profiles_[i].llf / n_;
  }

  // phi, q, r and the llf at x.
  void natural(std::span<const double> x, ArNoiseFit& fit) {
    fit.phi.resize(static_cast<std::size_t>(p_));
    constrain_stationary(x.first(static_cast<std::size_t>(p_)), fit.phi);
    const double noise = std::exp(x[p_]);
    ArmaLikelihood::Profile profile;
    likelihood_.profiles(fit.phi, {}, std::span<ArmaLikelihood::Profile>(&profile, 1),
                         std::span<const double>(&noise, 1));
    fit.q = profile.sigma2;
    fit.r = noise * profile.sigma2;
    fit.llf = profile.llf;
  }

 private:
  ArmaLikelihood likelihood_;
  double n_;
  int p_;
  std::vector<double> phis_, noises_;
  std::vector<ArmaLikelihood::Profile> profiles_;
};

// Hessian of the log-likelihood in (phi, q, r) by central differences.
Eigen::MatrixXd hessian(std::span<const double> z, const ArNoiseFit& fit, double var) {
  const int k = fit.p + 2;
  Eigen::VectorXd theta(k);
  for (int i = 0; i < fit.p; ++i) theta(i) = fit.phi[i];
  theta(fit.p) = fit.q;
  theta(fit.p + 1) = fit.r;
  // Steps of about eps^(1/4) of each parameter's scale, the balance of
  // truncation and rounding for a second difference: phi lives on a scale
  // of 1 whatever its value (a phi_2 near 0 must not get a step near 0),
  // q and r on their own size, but not below a hundredth of var(z).
  Eigen::VectorXd h(k);
  for (int i = 0; i < k; ++i) {
    h(i) = i < fit.p ? 1e-4 : 1e-4 * std::max(std::abs(theta(i)), 1e-2 * var);
  }
  auto f = [&](const Eigen::VectorXd& t) {
    return ar_noise_loglike(z, std::span<const double>(t.data(), static_cast<std::size_t>(fit.p)),
                            t(fit.p), t(fit.p + 1));
  };
  std::vector<std::pair<int, int>> entries;
  for (int i = 0; i < k; ++i)
    for (int j = i; j < k; ++j) entries.emplace_back(i, j);
  Eigen::MatrixXd out(k, k);
  parallel_for(entries.size(), [&](std::size_t e) {
    // Plain copies: clang 14 (the fuzz build) cannot capture structured
    // bindings in a lambda, which C++20 allows.
    const int i = entries[e].first, j = entries[e].second;
    auto at = [&](double si, double sj) {
      Eigen::VectorXd t = theta;
      t(i) += si * h(i);
      t(j) += sj * h(j);
      return f(t);
    };
    const double v = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * h(i) * h(j));
    out(i, j) = out(j, i) = v;
  });
  return out;
}

// Sum over the record of log f_t + v_t^2 / f_t (innovation v_t, its
// variance f_t) by the Kalman filter of the companion form, the state drawn
// from its stationary distribution; +inf when an innovation variance is not
// positive. The order is a template parameter so that the state lives in
// registers: this loop is nearly all of an identification's time.
template <int P>
double innovation_sum(std::span<const double> z, std::span<const double> phi_in, double q,
                      double r) {
  using Fixed = Eigen::Matrix<double, P, P>;
  using FixedVector = Eigen::Matrix<double, P, 1>;
  Fixed f = Fixed::Zero();
  for (int j = 0; j < P; ++j) f(0, j) = phi_in[j];
  for (int i = 1; i < P; ++i) f(i, i - 1) = 1.0;
  Fixed cov = stationary_covariance(f, q);
  FixedVector state = FixedVector::Zero();
  double sum = 0.0;
  std::size_t t = 0;
  const std::size_t n = z.size();
  for (; t < n; ++t) {
    const double v = z[t] - state(0);
    const double ft = cov(0, 0) + r;
    if (!(ft > 0.0)) return std::numeric_limits<double>::infinity();
    const FixedVector gain = cov.col(0) / ft;
    sum += std::log(ft) + v * v / ft;
    state = f * (state + gain * v);
    const Fixed filtered = cov - gain * cov.row(0);
    Fixed next = f * filtered * f.transpose();
    next(0, 0) += q;
    // Once the predicted covariance stops changing, so do the gain and
    // the innovation variance: the rest costs O(P) per sample.
    const bool steady = (next - cov).cwiseAbs().maxCoeff() <= 1e-14 * next(0, 0);
    cov = next;
    if (steady) {
      ++t;
      break;
    }
  }
  if (t == n) return sum;
  const double steady_f = cov(0, 0) + r;
  const double log_f = std::log(steady_f);
  double gain[P], phi[P], x[P];
  for (int i = 0; i < P; ++i) {
    gain[i] = cov(i, 0) / steady_f;
    phi[i] = phi_in[i];
    x[i] = state(i);
  }
  for (; t < n; ++t) {
    const double v = z[t] - x[0];
    sum += log_f + v * v / steady_f;
    // x <- F (x + K v), F the companion matrix: the first row is phi, the
    // others shift the state down by one.
    double filtered[P];
    for (int i = 0; i < P; ++i) filtered[i] = x[i] + gain[i] * v;
    double top = 0.0;
    for (int j = 0; j < P; ++j) top += phi[j] * filtered[j];
    for (int i = P - 1; i > 0; --i) x[i] = filtered[i - 1];
    x[0] = top;
  }
  return sum;
}

}  // namespace

double ar_noise_loglike(std::span<const double> z, std::span<const double> phi, double q,
                        double r) {
  const auto p = static_cast<int>(phi.size());
  if (p < 1 || p > kMaxArNoiseOrder || !(q > 0.0) || !(r >= 0.0) || !std::isfinite(q) ||
      !std::isfinite(r) || !is_stationary(phi)) {
    return kMinusInfinity;
  }
  double sum = 0.0;
  switch (p) {
    case 1:
      sum = innovation_sum<1>(z, phi, q, r);
      break;
    case 2:
      sum = innovation_sum<2>(z, phi, q, r);
      break;
    default:
      sum = innovation_sum<3>(z, phi, q, r);
      break;
  }
  if (!std::isfinite(sum)) return kMinusInfinity;
  const double n = static_cast<double>(z.size());
  return -0.5 * (n * std::log(2.0 * std::numbers::pi) + sum);
}

ArNoiseFit fit_ar_noise(std::span<const double> z, int p) {
  if (p < 1 || p > kMaxArNoiseOrder) {
    throw std::invalid_argument("AR + noise fit: p must be in [1, " +
                                std::to_string(kMaxArNoiseOrder) + "], got " + std::to_string(p));
  }
  if (z.size() < static_cast<std::size_t>(10 * (p + 2))) {
    throw std::invalid_argument("AR + noise fit: " + std::to_string(z.size()) +
                                " samples are too few for p = " + std::to_string(p));
  }
  const double var = variance_of(z);
  ArNoiseFit best;
  best.p = p;
  best.llf = kMinusInfinity;
  QuasiNewtonOptions options;
  options.bound = 30.0;  // log(r / q) -> -30 is r = 1e-13 q: the boundary r = 0
  // The starts are independent: searched on every core, then compared in
  // their order, so the result does not depend on the number of cores.
  constexpr double kShares[] = {0.1, 0.5, 0.9};
  QuasiNewtonResult results[std::size(kShares)];
  parallel_for(std::size(kShares), [&](std::size_t i) {
    ProfiledSearch search(z, p);
    results[i] = minimize_bfgs(
        [&](std::span<const double> x) { return search.value(x); },
        ProfiledSearch::from_moments(moment_start(z, p, kShares[i])), options,
        [&](std::span<const double> points, std::span<double> out) { search.values(points, out); });
  });
  ProfiledSearch search(z, p);
  for (std::size_t i = 0; i < std::size(kShares); ++i) {
    const double share = kShares[i];
    const QuasiNewtonResult& result = results[i];
    ++best.starts_tried;
    const double llf = -result.value * static_cast<double>(z.size());
    if (!(llf > best.llf)) continue;
    search.natural(result.x, best);
    best.converged = result.converged;
    char name[32];
    std::snprintf(name, sizeof name, "r=%.1f var", share);
    best.start_won = name;
  }
  if (!std::isfinite(best.llf)) {
    best.note = "no start reached a finite likelihood";
    return best;
  }
  // Boundaries first: there the information matrix says nothing useful.
  const double tiny = 1e-8 * var;
  if (best.r < tiny) {
    best.note =
        "r is at zero: the record shows no measurement noise apart from the AR innovations, so "
        "all of the noise is taken as process noise (q)";
    return best;
  }
  if (best.q < tiny) {
    best.note = "q is at zero: the record looks like measurement noise alone";
    return best;
  }
  const Eigen::MatrixXd information = -hessian(z, best, var);
  const Eigen::LLT<Eigen::MatrixXd> llt(information);
  if (llt.info() != Eigen::Success || !information.allFinite()) {
    best.note =
        "the likelihood is flat in some direction at the optimum (information matrix not "
        "positive definite): q and r cannot be told apart from this record";
    return best;
  }
  const Eigen::MatrixXd covariance =
      llt.solve(Eigen::MatrixXd::Identity(information.rows(), information.cols()));
  for (Eigen::Index i = 0; i < covariance.rows(); ++i) {
    best.std_errors.push_back(std::sqrt(covariance(i, i)));
  }
  const double se_q = best.std_errors[p], se_r = best.std_errors[p + 1];
  best.identifiable = se_q < best.q && se_r < best.r;
  if (!best.identifiable) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "q and r are not identifiable from this record: q = %.3g +- %.2g, r = %.3g +- "
                  "%.2g (a standard error larger than its estimate)",
                  best.q, se_q, best.r, se_r);
    best.note = text;
  }
  return best;
}

}  // namespace model_identifier
