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

// Evaluates x + steps[j] d for j < trials in one batch; returns the j of
// the lowest value that passes Armijo's condition and is below `below`
// (then in `value`), or -1.
int best_of_batch(Counted& f, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double fx,
                  double slope, const double* steps, int trials, double below, double& value) {
  const Eigen::Index k = x.size();
  f.points.resize(static_cast<std::size_t>(trials * k));
  f.values.resize(static_cast<std::size_t>(trials));
  for (int j = 0; j < trials; ++j)
    Eigen::Map<Eigen::VectorXd>(f.points.data() + j * k, k) = x + steps[j] * d;
  f.batch(f.points, f.values);
  f.evaluations += trials;
  int chosen = -1;
  for (int j = 0; j < trials; ++j) {
    const double v = Counted::finite_or_inf(f.values[static_cast<std::size_t>(j)]);
    if (v <= fx + 1e-4 * steps[j] * slope && v < below) {
      chosen = j;
      below = value = v;
    }
  }
  return chosen;
}

void take_point(const Counted& f, Eigen::Index k, int chosen, Eigen::VectorXd& x_new) {
  x_new = Eigen::Map<const Eigen::VectorXd>(f.points.data() + chosen * k, k);
}

constexpr int kTrials = 4;

// The longest trial step of a first batch was the best, several
// iterations running: the line may fall further. Where the objective is
// concave along it (flat stretches of the likelihood far from the optimum,
// where the gradient grows on the way) BFGS skips its update and its
// steps keep one length, so the search would crawl there at four times a
// step per iteration: on an uncentered record the AR(1) fits crossed such
// a stretch in 900 iterations. Steps of 2-16, then 32-256, then 512-4096
// times the accepted one cross it in a few batches.
constexpr int kExtensions = 3;
constexpr int kStreakBeforeExtending = 2;

void extend(Counted& f, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double fx, double slope,
            double& step, Eigen::VectorXd& x_new, double& f_new) {
  for (int e = 0; e < kExtensions; ++e) {
    double steps[kTrials];
    for (int j = 0; j < kTrials; ++j) steps[j] = step * static_cast<double>(2 << j);
    const int chosen = best_of_batch(f, x, d, fx, slope, steps, kTrials, f_new, f_new);
    if (chosen < 0) return;
    step = steps[chosen];
    take_point(f, x.size(), chosen, x_new);
    if (chosen != kTrials - 1) return;
  }
}

// With a batch objective the trial steps cost about one evaluation four at
// a time, so the search also looks beyond the full step: 4, 2, 1, 1/2, then
// on halving; of the steps of a batch that pass Armijo's condition the
// lowest value wins. On the long curved valleys of over-parameterized
// ARMA likelihoods (near-cancelling roots, roots near the unit circle) the
// one-step-at-a-time search crawls for hundreds of iterations; this one
// takes up to 4 times its step where the valley allows, and more after a
// streak of such steps (extend). took_longest: the step of 4 won.
bool backtrack_batched(Counted& f, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double fx,
                       double slope, double& step, Eigen::VectorXd& x_new, double& f_new,
                       bool may_extend, bool& took_longest) {
  took_longest = false;
  step *= 4;
  for (int ls = 0; ls < kBacktracks; ls += kTrials) {
    const int trials = std::min(kTrials, kBacktracks - ls);
    double steps[kTrials];
    for (int j = 0; j < trials; ++j) steps[j] = j == 0 ? step : steps[j - 1] * 0.5;
    const int chosen = best_of_batch(f, x, d, fx, slope, steps, trials,
                                     std::numeric_limits<double>::infinity(), f_new);
    if (chosen >= 0) {
      step = steps[chosen];
      take_point(f, x.size(), chosen, x_new);
      took_longest = ls == 0 && chosen == 0;
      if (took_longest && may_extend) extend(f, x, d, fx, slope, step, x_new, f_new);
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
  // h has had no BFGS update since it was last reset (a multiple of the
  // identity): a failed line search along it is a failed steepest descent.
  bool descent_only = true;
  int stalls = 0;
  int longest_streak = 0;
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
      descent_only = true;
      d = -g;
      slope = g.dot(d);
    }
    double step = 1.0;
    double f_new = std::numeric_limits<double>::infinity();
    bool took_longest = false;
    const bool accepted =
        f.batch ? backtrack_batched(f, x, d, fx, slope, step, x_new, f_new,
                                    longest_streak >= kStreakBeforeExtending, took_longest)
                : backtrack(f, x, d, fx, slope, step, x_new, f_new);
    longest_streak = took_longest ? longest_streak + 1 : 0;
    if (!accepted) {
      if (descent_only) break;  // steepest descent also failed: stuck
      h.setIdentity();
      first_update = true;
      descent_only = true;
      continue;
    }
    gradient(f, x_new, options.difference_step, g_new);
    s = x_new - x;
    y = g_new - g;
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      if (first_update) {
        // Nocedal & Wright (6.20), whatever the steps below made of h.
        h = Eigen::MatrixXd::Identity(k, k) * (sy / y.squaredNorm());
        first_update = false;
      }
      descent_only = false;
      const double rho = 1.0 / sy;
      const Eigen::VectorXd hy = h * y;
      h += rho *
           ((1.0 + rho * y.dot(hy)) * s * s.transpose() - hy * s.transpose() - s * hy.transpose());
    } else if (step > 1) {
      // No positive curvature measured along s (the objective concave
      // there, or a gradient probe past the domain's edge): keep the
      // length of the step that worked, or the next one starts as short.
      h *= step;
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
