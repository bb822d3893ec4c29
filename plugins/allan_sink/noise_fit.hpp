#pragma once
// The noise terms of an inertial sensor fitted to its Allan variance curve:
// the model of IEEE Std 952-1997 (gyroscopes, Annex C) and IEEE Std
// 1293-1998 (accelerometers),
//
//   AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2
//
// (quantization Q, white noise N = angle / velocity random walk, bias
// instability B, rate random walk K, rate ramp R), fitted over the whole
// curve by weighted least squares in the variance, each coefficient squared
// kept non-negative. Framework-free: works on a Curve.
#include <array>
#include <cstddef>
#include <vector>

#include "allan_curve.hpp"

namespace allan {

enum class NoiseTerm : std::size_t {
  kQuantization = 0,
  kWhite = 1,
  kBiasInstability = 2,
  kRateRandomWalk = 3,
  kRateRamp = 4,
};
inline constexpr std::size_t kNoiseTermCount = 5;
inline constexpr std::array<NoiseTerm, kNoiseTermCount> kNoiseTerms = {
    NoiseTerm::kQuantization, NoiseTerm::kWhite, NoiseTerm::kBiasInstability,
    NoiseTerm::kRateRandomWalk, NoiseTerm::kRateRamp};

// The Allan variance one unit of the coefficient squared contributes at tau:
// 3/tau^2, 1/tau, 2 ln2/pi, tau/3, tau^2/2.
double term_basis(NoiseTerm term, double tau);
// "Q", "N", "B", "K", "R".
const char* term_symbol(NoiseTerm term);
// "quantization", "white_noise", "bias_instability", "rate_random_walk", "rate_ramp".
const char* term_key(NoiseTerm term);
// The model term as a formula, e.g. "AVAR = N^2 / tau".
const char* term_formula(NoiseTerm term);

struct FittedTerm {
  bool enabled = true;
  // True when the term is part of the fit's solution (coefficient > 0); a
  // term at zero is not seen by the curve, only bounded.
  bool resolved = false;
  double value = 0.0;  // Q, N, B, K or R, in the stream's unit times its term's unit
  double std_error =
      0.0;  // of `value` (delta method from the coefficient squared); 0 when unresolved
  // For a term the fit did not resolve: the largest value whose
  // contribution alone stays below every point's upper confidence end
  // (adev_hi^2), a conservative bound. NaN for a resolved term.
  double upper_bound = 0.0;
  // Curve points where this term contributes most to the model, and their tau range.
  std::size_t dominant_points = 0;
  double dominant_tau_first = 0.0;
  double dominant_tau_last = 0.0;
};

struct FitOptions {
  // The rate ramp is left out unless asked for: over the few long-tau points
  // of a record, one realization of a rate random walk often looks like a
  // drift, and a fit free to choose takes the ramp where the sensor has a
  // random walk (and a Kalman filter wants K).
  std::array<bool, kNoiseTermCount> enabled = {true, true, true, true, false};
  // Relative model error per point, added in quadrature to the estimate's
  // own scatter sqrt(2 / EDF): a real sensor's curve departs from the pure
  // power laws (the anti-alias filter bends the first octaves), and without
  // it the shortest taus, with the most terms, decide the fit alone.
  double model_error = 0.05;
  // Correlation of the AVAR estimates of two points one octave apart (they
  // average the same samples); it falls off as rho^octaves. Without it the
  // points count as independent and the standard errors come out too small.
  double octave_correlation = 0.5;
};

struct NoiseFit {
  std::array<FittedTerm, kNoiseTermCount> terms;
  std::size_t points = 0;  // curve points used (those with adev > 0)
  double chi2 = 0.0;       // weighted sum of squared residuals at the solution
  std::size_t dof = 0;     // points minus resolved terms
  // chi2 / dof; when above 1 the standard errors are scaled by its square
  // root (the scatter says the model fits worse than the weights claim).
  double reduced_chi2 = 0.0;
  bool errors_scaled = false;
  int iterations = 0;  // reweighting passes until the coefficients settled
  // Model ADEV at every curve point (0 for points not used).
  std::vector<double> model_adev;

  const FittedTerm& term(NoiseTerm t) const { return terms[static_cast<std::size_t>(t)]; }
  // The model's Allan variance at tau, in total or of one term.
  double model_avar(double tau) const;
  double term_avar(NoiseTerm t, double tau) const;
};

// Fits the model to the curve. Each point is weighted by the variance of
// its estimate, AVAR^2 (2 / EDF + model_error^2), with the AVAR of the
// current model and the EDF of NIST SP 1065 Table 5 for the noise type of
// the term that dominates there (iteratively reweighted until the
// coefficients settle). The non-negative solution is exact: the best
// unconstrained fit over every subset of the enabled terms, keeping the
// subsets whose coefficients are all positive. Needs at least one point;
// throws std::invalid_argument when no term is enabled.
NoiseFit fit_noise_model(const Curve& curve, const FitOptions& options = {});

}  // namespace allan
