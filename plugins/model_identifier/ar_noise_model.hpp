#pragma once
// An AR(p) state observed with white measurement noise,
//   x_k = phi_1 x_{k-1} + ... + phi_p x_{k-p} + w_k,   z_k = x_k + v_k,
//   var w = q (process), var v = r (measurement),
// the model an AR Kalman filter runs on: its exact Gaussian log-likelihood
// (state drawn from its stationary distribution, as statsmodels'
// SARIMAX(order=(p, 0, 0), measurement_error=True) computes it) and its
// maximum-likelihood fit, with standard errors from the observed
// information and a plain statement when q and r cannot be told apart.
#include <span>
#include <string>
#include <vector>

namespace model_identifier {

inline constexpr int kMaxArNoiseOrder = 3;

// Exact log-likelihood of the zero-mean series z (the caller centers it) at
// a stationary phi (1 <= size <= kMaxArNoiseOrder), q > 0 and r >= 0; -inf
// for parameters outside that domain.
double ar_noise_loglike(std::span<const double> z, std::span<const double> phi, double q, double r);

struct ArNoiseFit {
  int p = 0;
  std::vector<double> phi;
  double q = 0.0;  // process variance
  double r = 0.0;  // measurement variance
  double llf = 0.0;
  // Standard errors of phi_1..phi_p, q, r from the inverse observed
  // information (numerical Hessian of the log-likelihood); empty when the
  // Hessian is not positive definite.
  std::vector<double> std_errors;
  bool converged = false;  // gradient-norm stop of the optimizer
  int starts_tried = 0;
  std::string start_won;  // "r=0.05 var" ... the share of the variance given to r
  // False when the record does not separate q from r: the information
  // matrix is singular, an estimate sits at zero, or its standard error
  // exceeds it. `note` says which, in words.
  bool identifiable = false;
  std::string note;
};

// Fits the model to the zero-mean series z by exact maximum likelihood
// (BFGS over phi in statsmodels' stationary parameterization and log q,
// log r), from several moment starts: the sample autocovariances with a
// share of var(z) assigned to r. Throws std::invalid_argument for p outside
// [1, kMaxArNoiseOrder] or fewer than 10 (p + 2) samples.
ArNoiseFit fit_ar_noise(std::span<const double> z, int p);

}  // namespace model_identifier
