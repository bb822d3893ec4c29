#include "arma_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "arma_likelihood.hpp"
#include "arma_transform.hpp"
#include "correlogram.hpp"
#include "dual.hpp"
#include "quasi_newton.hpp"

namespace model_identifier {

std::vector<double> ArmaFit::params() const {
  std::vector<double> out;
  if (constant) out.push_back(mean);
  out.insert(out.end(), ar.begin(), ar.end());
  out.insert(out.end(), ma.begin(), ma.end());
  out.push_back(sigma2);
  return out;
}

void arma_start_values(std::span<const double> y, int p, int q, bool constant,
                       std::vector<double>& ar, std::vector<double>& ma) {
  // statsmodels SARIMAX.start_params / _conditional_sum_squares, so that
  // the local search starts where statsmodels' does and, on the flat,
  // multi-modal likelihoods of over-parameterized candidates, usually ends
  // in the same basin:
  //   z = y - mean (trend "c" is a regression on a constant);
  //   k = 2q, r = max(3q, p);
  //   q > 0: long AR(k) by least squares (no constant) on z[k:], residuals e;
  //   z_t on z_{t-1..t-p}, e_{t-1..t-q} for t = r..n-1 by least squares;
  //   non-stationary AR or non-invertible MA start values are set to zero.
  const int n = static_cast<int>(y.size());
  ar.assign(p, 0.0);
  ma.assign(q, 0.0);
  if (p == 0 && q == 0) return;
  double mean = 0;
  if (constant) {
    for (double v : y) mean += v;
    mean /= n;
  }
  std::vector<double> z(n);
  for (int i = 0; i < n; ++i) z[i] = y[i] - mean;
  const int k = 2 * q;
  const int r = std::max(k + q, p);
  if (n - r <= p + q || n - k <= k) return;  // too few observations: zeros
  std::vector<double> e(n, 0.0);             // e[t] for t >= k
  if (q > 0) {
    Eigen::MatrixXd a(n - k, k);
    Eigen::VectorXd b(n - k);
    for (int t = k; t < n; ++t) {
      for (int j = 1; j <= k; ++j) a(t - k, j - 1) = z[t - j];
      b[t - k] = z[t];
    }
    const Eigen::VectorXd beta = a.completeOrthogonalDecomposition().solve(b);
    const Eigen::VectorXd res = b - a * beta;
    for (int t = k; t < n; ++t) e[t] = res[t - k];
  }
  Eigen::MatrixXd a(n - r, p + q);
  Eigen::VectorXd b(n - r);
  for (int t = r; t < n; ++t) {
    for (int j = 1; j <= p; ++j) a(t - r, j - 1) = z[t - j];
    for (int j = 1; j <= q; ++j) a(t - r, p + j - 1) = e[t - j];
    b[t - r] = z[t];
  }
  const Eigen::VectorXd beta = a.completeOrthogonalDecomposition().solve(b);
  if (!beta.allFinite()) return;
  for (int j = 0; j < p; ++j) ar[j] = beta[j];
  for (int j = 0; j < q; ++j) ma[j] = beta[p + j];
  if (!is_stationary(ar)) std::fill(ar.begin(), ar.end(), 0.0);
  std::vector<double> neg(ma.size());
  for (std::size_t j = 0; j < ma.size(); ++j) neg[j] = -ma[j];
  if (!is_stationary(neg)) std::fill(ma.begin(), ma.end(), 0.0);  // invertible theta
}

namespace {

// The local searches of one candidate. The objective is -llf / n over the
// unconstrained parameters (statsmodels' transform: AR directly, MA through
// -theta), with the mean and sigma^2 concentrated out, so the same (phi,
// theta) is a valid start for either trend.
class CandidateSearch {
 public:
  CandidateSearch(std::span<const double> y, int p, int q, bool constant, const StopCheck& stop)
      : stop_(stop),
        likelihood_(y, p, q, constant),
        n_(static_cast<double>(y.size())),
        p_(p),
        q_(q),
        constant_(constant),
        phi_(p),
        theta_(q) {}

  // The unconstrained point of (ar, ma); false when they are not
  // stationary / invertible (then no start can be made from them).
  bool unconstrained(std::span<const double> ar, std::span<const double> ma,
                     std::vector<double>& x) const {
    x.assign(p_ + q_, 0.0);
    std::vector<double> neg_ma(ma.size());
    for (std::size_t j = 0; j < ma.size(); ++j) neg_ma[j] = -ma[j];
    return unconstrain_stationary(ar, std::span<double>(x.data(), p_)) &&
           unconstrain_stationary(neg_ma, std::span<double>(x.data() + p_, q_));
  }

  double value(std::span<const double> x) {
    if (stop_ && stop_()) throw FitStopped();
    unpack(x);
    return -likelihood_.profile(phi_, theta_).llf / n_;
  }

  // The transform maps partial autocorrelations r in (-1, 1) to
  // u = r / sqrt(1 - r^2); |u| > 1e4 is |r| > 1 - 5e-9, a root on the unit
  // circle to within rounding of the likelihood: a maximum there is not
  // attained (the supremum is approached, not reached; trend-n fits of data
  // far from zero, phi -> 1), and the search stops instead of crawling on.
  static constexpr double kUnitCircle = 1e4;

  // The objective at several points: their filters run interleaved.
  void values(std::span<const double> points, std::span<double> out) {
    if (stop_ && stop_()) throw FitStopped();
    const std::size_t k = static_cast<std::size_t>(p_ + q_), count = out.size();
    batch_phi_.resize(count * static_cast<std::size_t>(p_));
    batch_theta_.resize(count * static_cast<std::size_t>(q_));
    batch_profiles_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      unpack(points.subspan(i * k, k));
      std::copy(phi_.begin(), phi_.end(), batch_phi_.begin() + i * p_);
      std::copy(theta_.begin(), theta_.end(), batch_theta_.begin() + i * q_);
    }
    likelihood_.profiles(batch_phi_, batch_theta_, batch_profiles_);
    for (std::size_t i = 0; i < count; ++i) out[i] = -batch_profiles_[i].llf / n_;
  }

  // The objective and its exact gradient (ArmaLikelihood::profile_gradient)
  // in the unconstrained parameters: the transform's Jacobians carry the
  // derivatives from x to (phi, theta).
  double value_and_gradient(std::span<const double> x, std::span<double> gradient) {
    if (stop_ && stop_()) throw FitStopped();
    const std::size_t p = static_cast<std::size_t>(p_), q = static_cast<std::size_t>(q_);
    const std::size_t k = p + q;
    double jp[kTangents * kTangents], jq[kTangents * kTangents];
    constrain_stationary_jacobian(x.subspan(0, p), phi_, std::span<double>(jp, p * p));
    constrain_stationary_jacobian(x.subspan(p, q), theta_, std::span<double>(jq, q * q));
    for (double& v : theta_) v = -v;
    dphi_.assign(p * k, 0.0);
    dtheta_.assign(q * k, 0.0);
    for (std::size_t i = 0; i < p; ++i)
      for (std::size_t j = 0; j < p; ++j) dphi_[i * k + j] = jp[i * p + j];
    for (std::size_t i = 0; i < q; ++i)  // theta = -(the constrained values)
      for (std::size_t j = 0; j < q; ++j) dtheta_[i * k + p + j] = -jq[i * q + j];
    const ArmaLikelihood::Profile at =
        likelihood_.profile_gradient(phi_, theta_, dphi_, dtheta_, static_cast<int>(k), gradient);
    for (double& g : gradient) g = -g / n_;
    return -at.llf / n_;
  }

  QuasiNewtonResult search(std::vector<double> x0) {
    QuasiNewtonOptions options;
    options.bound = kUnitCircle;
    return minimize_bfgs(
        [this](std::span<const double> x) { return value(x); }, std::move(x0), options,
        [this](std::span<const double> points, std::span<double> out) { values(points, out); });
  }

  ArmaFit result(const QuasiNewtonResult& opt) {
    unpack(opt.x);
    const ArmaLikelihood::Profile best = likelihood_.profile(phi_, theta_);
    ArmaFit fit;
    fit.p = p_;
    fit.q = q_;
    fit.constant = constant_;
    fit.ar = phi_;
    fit.ma = theta_;
    fit.mean = best.mean;
    fit.sigma2 = best.sigma2;
    fit.llf = best.llf;
    const double k = fit.parameter_count();
    fit.aic = -2.0 * fit.llf + 2.0 * k;
    fit.bic = -2.0 * fit.llf + std::log(n_) * k;
    fit.converged = opt.converged;
    fit.at_unit_circle = opt.at_bound;
    fit.gradient_norm = opt.gradient_norm;
    fit.iterations = opt.iterations;
    return fit;
  }

  double n() const { return n_; }

 private:
  void unpack(std::span<const double> x) {
    constrain_stationary(x.subspan(0, p_), phi_);
    constrain_stationary(x.subspan(p_, q_), theta_);
    for (double& v : theta_) v = -v;
  }

  const StopCheck& stop_;
  ArmaLikelihood likelihood_;
  double n_;
  int p_, q_;
  bool constant_;
  std::vector<double> phi_, theta_;
  std::vector<double> batch_phi_, batch_theta_;
  std::vector<ArmaLikelihood::Profile> batch_profiles_;
  std::vector<double> dphi_, dtheta_;
};

}  // namespace

ArmaFit fit_arma(std::span<const double> y, int p, int q, bool constant, bool from_zeros,
                 const StopCheck& stop) {
  if (p + q > kMaxTransformOrder * 2 || p > kMaxArmaOrder || q > kMaxArmaOrder) {
    throw std::invalid_argument("fit_arma: orders above " + std::to_string(kMaxArmaOrder));
  }
  CandidateSearch search(y, p, q, constant, stop);
  std::vector<double> ar, ma;
  arma_start_values(y, p, q, constant, ar, ma);
  // Unconstrained start; a part that cannot be inverted starts at zero.
  std::vector<double> x0(p + q, 0.0), part;
  if (search.unconstrained(ar, std::vector<double>(q, 0.0), part)) {
    std::copy_n(part.begin(), p, x0.begin());
  }
  if (search.unconstrained(std::vector<double>(p, 0.0), ma, part)) {
    std::copy(part.begin() + p, part.end(), x0.begin() + p);
  }
  // Two local searches: from statsmodels' start (so that we usually land
  // where it does) and from white noise (all zeros); the likelihood of an
  // over-parameterized ARMA has several maxima and either start can miss
  // the better one. The higher maximum wins. fit_arma_grid adds warm starts.
  QuasiNewtonResult opt = search.search(x0);
  int evaluations = opt.evaluations;
  int starts = 1;
  const char* won = "statsmodels start";
  if (from_zeros && p + q > 0) {
    const QuasiNewtonResult from_zero = search.search(std::vector<double>(p + q, 0.0));
    evaluations += from_zero.evaluations;
    ++starts;
    if (from_zero.value < opt.value - 1e-12) opt = from_zero, won = "zeros";
  }
  ArmaFit fit = search.result(opt);
  fit.evaluations = evaluations;
  fit.starts_tried = starts;
  fit.start_won = won;
  return fit;
}

ArmaSearch search_arma(std::span<const double> y, const ArmaFit& of, std::span<const double> ar,
                       std::span<const double> ma, const StopCheck& stop) {
  CandidateSearch search(y, of.p, of.q, of.constant, stop);
  ArmaSearch out;
  std::vector<double> x0;
  if (!search.unconstrained(ar, ma, x0)) return out;
  const QuasiNewtonResult opt = search.search(x0);
  out.ran = true;
  out.evaluations = opt.evaluations;
  out.value = opt.value;
  out.n = search.n();
  // Only an end above `of` can be taken: a fit only ever rises.
  out.higher = opt.value < -of.llf / search.n();
  if (out.higher) out.fit = search.result(opt);
  return out;
}

bool take_search(ArmaFit& fit, ArmaSearch&& search, const char* label) {
  if (!search.ran) return false;
  // One evaluation more for the comparison with the optimum so far, as
  // counted since the searches ran one after the other.
  fit.evaluations += 1 + search.evaluations;
  ++fit.starts_tried;
  if (!search.higher || !(search.value < -fit.llf / search.n)) return false;
  ArmaFit better = std::move(search.fit);
  better.evaluations = fit.evaluations;
  better.starts_tried = fit.starts_tried;
  better.start_won = label;
  fit = std::move(better);
  return true;
}

void take_exact_verdict(std::span<const double> y, ArmaFit& fit) {
  const int k = fit.p + fit.q;
  if (k == 0 || k > kTangents) return;
  const StopCheck never;  // CandidateSearch keeps a reference: it must outlive the search
  CandidateSearch search(y, fit.p, fit.q, fit.constant, never);
  std::vector<double> x, gradient(static_cast<std::size_t>(k));
  if (!search.unconstrained(fit.ar, fit.ma, x)) return;
  search.value_and_gradient(x, gradient);
  double norm = 0;
  for (double g : gradient) norm = std::max(norm, std::abs(g));
  fit.gradient_norm = norm;
  // Below the search's stopping tolerance, or within the 100 times it
  // allows a search that stopped on a flat objective.
  fit.converged = !fit.at_unit_circle && norm < 100 * QuasiNewtonOptions{}.gradient_tolerance;
}

std::size_t best_fit(std::span<const ArmaFit> fits, Criterion criterion) {
  if (fits.empty()) throw std::invalid_argument("best_fit: no candidates");
  std::size_t best = 0;
  for (std::size_t i = 1; i < fits.size(); ++i) {
    const double a = criterion == Criterion::kAic ? fits[i].aic : fits[i].bic;
    const double b = criterion == Criterion::kAic ? fits[best].aic : fits[best].bic;
    if (a < b) best = i;
  }
  return best;
}

}  // namespace model_identifier
