#include "arma_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "arma_likelihood.hpp"
#include "arma_transform.hpp"
#include "correlogram.hpp"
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

ArmaFit fit_arma(std::span<const double> y, int p, int q, bool constant) {
  if (p + q > kMaxTransformOrder * 2 || p > kMaxArmaOrder || q > kMaxArmaOrder) {
    throw std::invalid_argument("fit_arma: orders above " + std::to_string(kMaxArmaOrder));
  }
  const ArmaLikelihood likelihood(y, p, q, constant);
  const double n = static_cast<double>(y.size());
  std::vector<double> ar, ma;
  arma_start_values(y, p, q, constant, ar, ma);
  // Unconstrained start: AR via the inverse transform; MA through -theta.
  std::vector<double> x0(p + q, 0.0), neg_ma(q);
  for (int j = 0; j < q; ++j) neg_ma[j] = -ma[j];
  if (!unconstrain_stationary(ar, std::span<double>(x0.data(), p))) std::fill_n(x0.begin(), p, 0.0);
  if (!unconstrain_stationary(neg_ma, std::span<double>(x0.data() + p, q)))
    std::fill(x0.begin() + p, x0.end(), 0.0);

  std::vector<double> phi(p), theta(q);
  auto unpack = [&](std::span<const double> x) {
    constrain_stationary(x.subspan(0, p), phi);
    constrain_stationary(x.subspan(p, q), theta);
    for (double& v : theta) v = -v;
  };
  const Objective objective = [&](std::span<const double> x) {
    unpack(x);
    return -likelihood.profile(phi, theta).llf / n;
  };
  // Two local searches: from statsmodels' start (so that we usually land
  // where it does) and from white noise (all zeros); the likelihood of an
  // over-parameterized ARMA has several maxima and either start can miss
  // the better one. The higher maximum wins.
  QuasiNewtonResult opt = minimize_bfgs(objective, x0);
  int evaluations = opt.evaluations;
  if (p + q > 0) {
    const QuasiNewtonResult from_zero = minimize_bfgs(objective, std::vector<double>(p + q, 0.0));
    evaluations += from_zero.evaluations;
    if (from_zero.value < opt.value - 1e-12) opt = from_zero;
  }
  unpack(opt.x);
  const ArmaLikelihood::Profile best = likelihood.profile(phi, theta);

  ArmaFit fit;
  fit.p = p;
  fit.q = q;
  fit.constant = constant;
  fit.ar = phi;
  fit.ma = theta;
  fit.mean = best.mean;
  fit.sigma2 = best.sigma2;
  fit.llf = best.llf;
  const double k = fit.parameter_count();
  fit.aic = -2.0 * fit.llf + 2.0 * k;
  fit.bic = -2.0 * fit.llf + std::log(n) * k;
  fit.converged = opt.converged;
  fit.iterations = opt.iterations;
  fit.evaluations = evaluations;
  return fit;
}

std::vector<ArmaFit> fit_arma_grid(std::span<const double> y, int max_p, int max_q,
                                   std::span<const bool> trends) {
  struct Task {
    bool constant;
    int p, q;
  };
  std::vector<Task> tasks;
  for (bool constant : trends)
    for (int p = 0; p <= max_p; ++p)
      for (int q = 0; q <= max_q; ++q) tasks.push_back({constant, p, q});
  std::vector<ArmaFit> fits(tasks.size());
  // The candidates are independent: workers take them from a shared
  // counter, the largest orders (the slowest fits) first so that no worker
  // is left with one long fit at the end; each result goes to its own slot,
  // so the output does not depend on the number of workers.
  std::vector<std::size_t> order(tasks.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return tasks[a].p + tasks[a].q > tasks[b].p + tasks[b].q;
  });
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < order.size();) {
      const Task& t = tasks[order[i]];
      try {
        fits[order[i]] = fit_arma(y, t.p, t.q, t.constant);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t helpers = std::min<std::size_t>(cores, tasks.size()) - 1;
  std::vector<std::thread> threads;
  threads.reserve(helpers);
  for (std::size_t i = 0; i < helpers; ++i) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return fits;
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
