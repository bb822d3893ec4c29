#pragma once
// A small BFGS minimizer with central-difference gradients and an Armijo
// backtracking line search, for the handful of unconstrained parameters of
// an ARMA likelihood. Allocates only at start-up, never per evaluation.
#include <functional>
#include <span>
#include <vector>

namespace model_identifier {

struct QuasiNewtonOptions {
  int max_iterations = 1000;
  double gradient_tolerance = 1e-8;  // on the infinity norm of the gradient
  double difference_step = 1e-6;     // relative step of the central differences
  // > 0: stop once a coordinate exceeds this magnitude (the caller's
  // parameterization maps the edge of its domain to infinity there).
  double bound = 0;
};

struct QuasiNewtonResult {
  std::vector<double> x;
  double value = 0;
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;
  double gradient_norm = 0;  // infinity norm of the gradient at x
  bool at_bound = false;     // stopped by options.bound
};

using Objective = std::function<double(std::span<const double>)>;
// The objective at values.size() points at once, point i in
// points[i k, (i + 1) k): the 2k probes of a gradient and the trial steps
// of a line search, which an objective may evaluate faster together than
// one by one. Must give what Objective gives at each point.
using BatchObjective =
    std::function<void(std::span<const double> points, std::span<double> values)>;

// Minimizes `f` from `x0`. Non-finite values count as +infinity. With
// `batch`, gradients and line searches are evaluated through it, and the
// line search, whose trial steps then cost about one evaluation four at a
// time, also tries steps of 4 and 2, and after a streak of winning steps
// of 4 steps up to 4096 times as long (quasi_newton.cpp says why).
QuasiNewtonResult minimize_bfgs(const Objective& f, std::vector<double> x0,
                                const QuasiNewtonOptions& options = {},
                                const BatchObjective& batch = {});

}  // namespace model_identifier
