#pragma once
// Exact Gaussian log-likelihood of a stationary ARMA(p, q) with optional
// mean, by the Kalman filter on Harvey's state-space form
//   alpha_{t+1} = T alpha_t + R e_t,  y_t - mu = [1 0 .. 0] alpha_t,
// T companion with phi in the first column, R = (1, theta_1, .., theta_{r-1})',
// r = max(p, q + 1), alpha_0 drawn from the stationary distribution
// (P_0 solves P = T P T' + R R'). This is the likelihood statsmodels' SARIMAX
// and ARIMA (statespace method) maximize.
//
// Speed: the filter runs with sigma^2 = 1 and both the variance and the mean
// are concentrated out (the innovations are affine in mu, with the same
// F_t, so mu has a closed-form GLS maximizer); once P_t has converged the
// filter switches to its steady state, which costs O(r) per sample, and
// where it would not converge within the record (an MA root near the unit
// circle) the state's remaining uncertainty is integrated out instead
// (arma_initial_state.hpp), also at O(r) per sample.
#include <span>
#include <vector>

namespace model_identifier {

constexpr int kMaxArmaOrder = 8;

class ArmaLikelihood {
 public:
  // Keeps a reference to `y`: it must outlive this object.
  ArmaLikelihood(std::span<const double> y, int p, int q, bool constant);

  struct Profile {
    double llf = 0;     // maximized over mean (if any) and sigma^2
    double mean = 0;    // GLS mean (0 without constant)
    double sigma2 = 0;  // innovation variance
  };
  // Concentrated log-likelihood at AR coefficients phi (size p) and MA
  // coefficients theta (size q), both assumed stationary / invertible.
  Profile profile(std::span<const double> phi, std::span<const double> theta) const;

  // The same at out.size() points at once, the AR coefficients of point i
  // in phis[i p, (i + 1) p), its MA coefficients likewise in thetas: the
  // filters of up to twelve points run interleaved (arma_filter.hpp), each
  // point's profile equal to profile()'s to the bit.
  // With `noises` (one per point), white noise of that variance relative
  // to sigma^2 is added to each measurement: the model is then ARMA plus
  // measurement noise (AR(p) + noise with q = 0, as ar_noise_model.hpp),
  // and sigma^2 is the state innovation variance.
  void profiles(std::span<const double> phis, std::span<const double> thetas,
                std::span<Profile> out, std::span<const double> noises = {}) const;

  // The profile at (phi, theta) and the exact gradient of its llf with
  // respect to k <= kTangents parameters x (dual.hpp), given the Jacobians
  // d phi_i / d x_j in dphi[i k + j] and d theta_i / d x_j in
  // dtheta[i k + j]: one pass of the filter on dual numbers
  // (arma_tangent_filter.hpp). Identity Jacobians give the gradient in
  // (phi, theta). Since the mean and sigma^2 are at their maximum, this is
  // also the gradient of the full log-likelihood there with the mean and
  // sigma^2 held. r = max(p, q + 1) must be at most kMaxArmaOrder + 1.
  Profile profile_gradient(std::span<const double> phi, std::span<const double> theta,
                           std::span<const double> dphi, std::span<const double> dtheta, int k,
                           std::span<double> gradient) const;

  // Full log-likelihood at given mean and sigma^2 (for checks against a
  // reference fit).
  double loglike(std::span<const double> phi, std::span<const double> theta, double mean,
                 double sigma2) const;

  // One-step prediction errors y_t - E[y_t | past] and their standardized
  // form e_t / sqrt(sigma^2 F_t), at given mean and sigma^2.
  void residuals(std::span<const double> phi, std::span<const double> theta, double mean,
                 double sigma2, std::vector<double>& raw, std::vector<double>& standardized) const;

  int p() const { return p_; }
  int q() const { return q_; }
  bool constant() const { return constant_; }
  std::size_t nobs() const { return y_.size(); }

 private:
  std::span<const double> y_;
  double ybar_ = 0;  // sample mean with a constant, else 0
  int p_, q_;
  bool constant_;
};

}  // namespace model_identifier
