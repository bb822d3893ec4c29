#pragma once
// ARMA(p, q) by exact Gaussian maximum likelihood, with or without a mean,
// stationarity and invertibility enforced by statsmodels' transform, and
// the order search over a (p, q, trend) grid.
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace model_identifier {

enum class Criterion { kAic, kBic };

struct ArmaFit {
  int p = 0;
  int q = 0;
  bool constant = false;   // statsmodels trend "c" (a mean) vs "n"
  std::vector<double> ar;  // phi_1..phi_p:   (1 - phi(L)) (y - mu) = (1 + theta(L)) e
  std::vector<double> ma;  // theta_1..theta_q
  double mean = 0;         // mu (0 without constant)
  double sigma2 = 0;       // innovation variance
  double llf = 0;
  double aic = 0;
  double bic = 0;
  bool converged = false;
  // The search stopped on the edge of the stationary / invertible region
  // (a root on the unit circle): the likelihood's supremum is there, not
  // attained; converged is then false.
  bool at_unit_circle = false;
  // Infinity norm of d(-llf/n)/d(unconstrained parameters) at the end:
  // exact from fit_arma_grid where p + q <= 6 (take_exact_verdict; then
  // converged is this norm < 1e-6), else the search's central differences.
  double gradient_norm = 0;
  int iterations = 0;
  int evaluations = 0;    // likelihood evaluations spent, every start included
  int starts_tried = 0;   // local searches run
  std::string start_won;  // where the winning search started
  // statsmodels' parameter order: [const], ar..., ma..., sigma2
  std::vector<double> params() const;
  int parameter_count() const { return p + q + (constant ? 1 : 0) + 1; }
  std::string_view trend() const { return constant ? "c" : "n"; }
};

// Starting values as statsmodels' SARIMAX computes them (Hannan-Rissanen
// style conditional least squares: a long AR for residuals, then lagged
// values and lagged residuals); zeros where they are not stationary /
// invertible.
void arma_start_values(std::span<const double> y, int p, int q, bool constant,
                       std::vector<double>& ar, std::vector<double>& ma);

// Asked before every likelihood evaluation of a search; true abandons the
// fits by throwing FitStopped (the graph was asked to stop: Ctrl-C). An
// ARMA(8,3) grid takes seconds, a stop must not wait for it.
using StopCheck = std::function<bool()>;
struct FitStopped : std::runtime_error {
  FitStopped() : std::runtime_error("stopped during the ARMA fits") {}
};

// Local searches from statsmodels' start and (from_zeros) from zeros; the
// better wins.
ArmaFit fit_arma(std::span<const double> y, int p, int q, bool constant, bool from_zeros = true,
                 const StopCheck& stop = {});

// One more local search of `of`'s candidate (its orders and trend) from
// (ar, ma), kept apart from `of` so that several searches of one candidate
// can run at once; take_search then keeps the best of them in a fixed
// order, so the result does not depend on which finished first.
struct ArmaSearch {
  bool ran = false;     // false: (ar, ma) not stationary / invertible
  int evaluations = 0;  // likelihood evaluations of the search
  double value = 0;     // -llf / n where it ended
  double n = 0;         // the samples
  bool higher = false;  // ended above `of`'s optimum; then `fit` is that end
  ArmaFit fit;
};
ArmaSearch search_arma(std::span<const double> y, const ArmaFit& of, std::span<const double> ar,
                       std::span<const double> ma, const StopCheck& stop = {});

// Counts `search` (its evaluations, one start) into fit, and replaces fit
// by where it ended (start_won = label) when that is higher than fit now
// is; then returns true.
bool take_search(ArmaFit& fit, ArmaSearch&& search, const char* label);

// fit.gradient_norm and fit.converged from the exact gradient at fit's
// optimum (ArmaLikelihood::profile_gradient, p + q <= kTangents; else
// unchanged) instead of the search's central differences: those cost less
// per search step (arma_tangent_filter.hpp), the exact one is the verdict.
// fit_arma and search_arma leave it to the caller; fit_arma_grid takes it
// on every candidate it returns.
void take_exact_verdict(std::span<const double> y, ArmaFit& fit);

// Every (p, q, trend) with p <= max_p, q <= max_q, trend in `trends`
// (false = "n", true = "c"), ordered trend-major, then p, then q: fit_arma
// from statsmodels' start for each, then warm starts (search_arma) from the
// optima of the nested neighbours (p-1, q), (p, q-1) and of the other trend,
// then (with `restarts`) restarts where an optimum is of a multi-modal shape
// (perturbed_starts.hpp), their gains carried to the candidates that nest
// it (arma_grid.cpp). The fits run on every core; the result does not
// depend on how many.
std::vector<ArmaFit> fit_arma_grid(std::span<const double> y, int max_p, int max_q,
                                   std::span<const bool> trends, bool restarts = true,
                                   const StopCheck& stop = {});

// Index of the smallest criterion (first one on ties).
std::size_t best_fit(std::span<const ArmaFit> fits, Criterion criterion);

}  // namespace model_identifier
