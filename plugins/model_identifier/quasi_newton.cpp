#include "quasi_newton.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace model_identifier {
namespace {

struct Counted {
  const Objective& f;
  const BatchObjective& batch;
  int evaluations = 0;
  std::vector<double> points, values;
  static double finite_or_inf(double v) {
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  }
  double operator()(const Eigen::VectorXd& x) {
    ++evaluations;
    return finite_or_inf(f(std::span<const double>(x.data(), static_cast<std::size_t>(x.size()))));
  }
};

// Central differences, the probes x +- h e_i evaluated together when the
// objective takes a batch.
void gradient(Counted& f, const Eigen::VectorXd& x, double rel_step, Eigen::VectorXd& g) {
  const Eigen::Index k = x.size();
  auto step = [&](Eigen::Index i) { return rel_step * std::max(1.0, std::abs(x[i])); };
  if (f.batch) {
    f.points.resize(static_cast<std::size_t>(2 * k * k));
    f.values.resize(static_cast<std::size_t>(2 * k));
    for (Eigen::Index i = 0; i < k; ++i) {
      double* up = f.points.data() + 2 * i * k;
      double* down = up + k;
      std::copy(x.data(), x.data() + k, up);
      std::copy(x.data(), x.data() + k, down);
      up[i] = x[i] + step(i);
      down[i] = x[i] - step(i);
    }
    f.batch(f.points, f.values);
    f.evaluations += static_cast<int>(2 * k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double up = Counted::finite_or_inf(f.values[static_cast<std::size_t>(2 * i)]);
      const double down = Counted::finite_or_inf(f.values[static_cast<std::size_t>(2 * i + 1)]);
      g[i] = (up - down) / (2.0 * step(i));
      if (!std::isfinite(g[i])) g[i] = 0.0;  // at a boundary of the domain
    }
    return;
  }
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double h = step(i);
    probe[i] = x[i] + h;
    const double up = f(probe);
    probe[i] = x[i] - h;
    const double down = f(probe);
    probe[i] = x[i];
    g[i] = (up - down) / (2.0 * h);
    if (!std::isfinite(g[i])) g[i] = 0.0;  // at a boundary of the domain
  }
}

// Armijo backtracking from `step`, halving up to kBacktracks times; on
// success x_new, f_new and step are the accepted point.
constexpr int kBacktracks = 50;

bool backtrack(Counted& f, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double fx,
               double slope, double& step, Eigen::VectorXd& x_new, double& f_new) {
  for (int ls = 0; ls < kBacktracks; ++ls) {
    x_new = x + step * d;
    f_new = f(x_new);
    if (f_new <= fx + 1e-4 * step * slope) return true;
    step *= 0.5;
  }
  return false;
}

// With a batch objective the trial steps cost about one evaluation four at
// a time, so the search also looks beyond the full step: 4, 2, 1, 1/2, then
// on halving; of the steps of a batch that pass Armijo's condition the
// lowest value wins. On the long curved valleys of over-parameterized
// ARMA likelihoods (near-cancelling roots, roots near the unit circle) the
// one-step-at-a-time search crawls for hundreds of iterations; this one
// takes up to 4 times its step where the valley allows.
bool backtrack_batched(Counted& f, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double fx,
                       double slope, double& step, Eigen::VectorXd& x_new, double& f_new) {
  constexpr int kTrials = 4;
  const Eigen::Index k = x.size();
  step *= 4;
  for (int ls = 0; ls < kBacktracks; ls += kTrials) {
    const int trials = std::min(kTrials, kBacktracks - ls);
    double steps[kTrials];
    f.points.resize(static_cast<std::size_t>(trials * k));
    f.values.resize(static_cast<std::size_t>(trials));
    for (int j = 0; j < trials; ++j) {
      steps[j] = j == 0 ? step : steps[j - 1] * 0.5;
      Eigen::Map<Eigen::VectorXd>(f.points.data() + j * k, k) = x + steps[j] * d;
    }
    f.batch(f.points, f.values);
    f.evaluations += trials;
    int chosen = -1;
    for (int j = 0; j < trials; ++j) {
      const double value = Counted::finite_or_inf(f.values[static_cast<std::size_t>(j)]);
      if (value <= fx + 1e-4 * steps[j] * slope && (chosen < 0 || value < f_new)) {
        chosen = j;
        f_new = value;
      }
    }
    if (chosen >= 0) {
      step = steps[chosen];
      x_new = Eigen::Map<const Eigen::VectorXd>(f.points.data() + chosen * k, k);
      return true;
    }
    step = steps[trials - 1] * 0.5;
  }
  return false;
}

}  // namespace

QuasiNewtonResult minimize_bfgs(const Objective& objective, std::vector<double> x0,
                                const QuasiNewtonOptions& options, const BatchObjective& batch) {
  Counted f{objective, batch, 0, {}, {}};
  const Eigen::Index k = static_cast<Eigen::Index>(x0.size());
  Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(x0.data(), k);
  QuasiNewtonResult result;
  double fx = f(x);
  if (k == 0) {
    result.value = fx;
    result.evaluations = f.evaluations;
    result.converged = std::isfinite(fx);
    return result;
  }
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(k, k);  // inverse Hessian estimate
  Eigen::VectorXd g(k), g_new(k), d(k), x_new(k), s(k), y(k);
  gradient(f, x, options.difference_step, g);
  bool first_update = true;
  int stalls = 0;
  for (int it = 0; it < options.max_iterations; ++it) {
    result.iterations = it;
    if (g.lpNorm<Eigen::Infinity>() < options.gradient_tolerance) {
      result.converged = true;
      break;
    }
    d = -h * g;
    double slope = g.dot(d);
    if (!(slope < 0)) {  // not a descent direction: restart from steepest descent
      h.setIdentity();
      d = -g;
      slope = g.dot(d);
    }
    double step = 1.0;
    double f_new = std::numeric_limits<double>::infinity();
    const bool accepted = f.batch ? backtrack_batched(f, x, d, fx, slope, step, x_new, f_new)
                                  : backtrack(f, x, d, fx, slope, step, x_new, f_new);
    if (!accepted) {
      if (h.isIdentity()) break;  // steepest descent also failed: stuck
      h.setIdentity();
      first_update = true;
      continue;
    }
    gradient(f, x_new, options.difference_step, g_new);
    s = x_new - x;
    y = g_new - g;
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      if (first_update) {
        h *= sy / y.squaredNorm();  // Nocedal & Wright (6.20)
        first_update = false;
      }
      const double rho = 1.0 / sy;
      const Eigen::VectorXd hy = h * y;
      h += rho *
           ((1.0 + rho * y.dot(hy)) * s * s.transpose() - hy * s.transpose() - s * hy.transpose());
    }
    const double decrease = fx - f_new;
    x = x_new;
    g = g_new;
    fx = f_new;
    result.iterations = it + 1;
    // Converged in value: the objective is flat to rounding twice in a row.
    stalls = decrease <= 1e-15 * (1.0 + std::abs(fx)) ? stalls + 1 : 0;
    if (stalls >= 2) {
      result.converged = g.lpNorm<Eigen::Infinity>() < 100 * options.gradient_tolerance;
      break;
    }
    if (options.bound > 0 && x.lpNorm<Eigen::Infinity>() > options.bound) {
      result.at_bound = true;
      break;
    }
  }
  if (g.lpNorm<Eigen::Infinity>() < options.gradient_tolerance) result.converged = true;
  result.x.assign(x.data(), x.data() + k);
  result.value = fx;
  result.gradient_norm = g.lpNorm<Eigen::Infinity>();
  result.evaluations = f.evaluations;
  return result;
}

}  // namespace model_identifier
