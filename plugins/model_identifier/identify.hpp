#pragma once
// The study's whole identification of one window of samples: ADF in three
// forms, ACF/PACF, the ARMA order search, the least-squares AR(1)
// coefficient, a white-noise test of the chosen model's residuals and the
// process / measurement noise split an AR(1) Kalman filter needs.
#include <span>
#include <string>
#include <vector>

#include "adf.hpp"
#include "arma_fit.hpp"
#include "correlogram.hpp"

namespace model_identifier {

struct IdentifyOptions {
  int max_p = 3;
  int max_q = 3;
  Criterion criterion = Criterion::kAic;
  bool center = false;  // subtract the window mean before everything else
  AdfAutolag adf_autolag = AdfAutolag::kAic;
  int adf_maxlag = -1;  // -1: statsmodels' default
  int acf_lags = 40;    // clamped to n/2 - 1
  PacfMethod pacf_method = PacfMethod::kYuleWalker;
  bool fit_without_constant = true;  // trend "n" candidates
  bool fit_with_constant = true;     // trend "c" candidates
  // Perturbed restarts of multi-modal optima (perturbed_starts.hpp): higher
  // maxima on some candidates, at up to twice the time of the fits.
  bool restarts = true;
  StopCheck stop;  // asked during the fits (empty: never stop)
};

// Kalman split of the noise for x_k = phi x_{k-1} + w_k (var q),
// z_k = x_k + v_k (var r). See noise_split() in identify.cpp for the formula.
struct NoiseSplit {
  // "ar_noise_ml" (exact likelihood of AR(p) + measurement noise, p the
  // best model's AR order), "arma11" (moment reading of the ARMA(1,1)
  // candidate, for a best model without AR part) or "innovations".
  std::string source;
  double phi = 0;                   // phi_1 of the split's state model
  std::vector<double> state_ar;     // its phi_1..phi_p (ar_noise_ml)
  double process_variance = 0;      // q
  double measurement_variance = 0;  // r
  double llf = 0;                   // ar_noise_ml: log-likelihood at (state_ar, q, r)
  std::vector<double> std_errors;   // ar_noise_ml: of phi_1..phi_p, q, r (empty: none)
  bool identifiable = false;        // q and r told apart by the record
  std::string note;                 // why not, in words
};

struct Identification {
  std::size_t n = 0;
  double mean = 0;  // mean of the window as given
  bool centered = false;
  std::vector<AdfResult> adf;  // n, c, ct
  std::vector<double> acf;
  std::vector<double> pacf;
  double band = 0;  // 1.96 / sqrt(n)
  std::vector<ArmaFit> candidates;
  std::size_t best = 0;
  double ar1_ls = 0;   // sum a_i a_{i+1} / sum_{i<n-1} a_i^2 of the centered window
  LjungBox ljung_box;  // standardized residuals of the best model
  NoiseSplit noise;
  // Candidates passed over for the best, each with why (choose_best).
  std::vector<std::string> notes;
};

// The candidate of the smallest criterion whose standardized residuals at
// its optimum are all finite, and those residuals. A search that ends
// where the filter has lost its precision (roots on the unit circle to
// within 1e-10) can report a likelihood the data do not support, and its
// residuals then overflow: such a candidate is passed over, with a note
// in `notes`, instead of failing the identification. Throws
// std::invalid_argument when no candidate has finite residuals.
std::size_t choose_best(std::span<const double> x, std::span<const ArmaFit> candidates,
                        Criterion criterion, std::vector<double>& standardized,
                        std::vector<std::string>& notes);

// Smallest window identify() accepts for the given orders.
std::size_t minimum_samples(int max_p, int max_q);

// Throws std::invalid_argument naming the problem (too few samples,
// non-finite sample with its index, constant series, bad option).
Identification identify(std::span<const double> x, const IdentifyOptions& options);

// The split from an AR(1)+noise reading of ARMA(1,1) (phi, theta, sigma2);
// false when that reading has no non-negative q and r.
bool arma11_noise_split(double phi, double theta, double sigma2, NoiseSplit& out);

}  // namespace model_identifier
