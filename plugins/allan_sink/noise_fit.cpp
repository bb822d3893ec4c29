#include "noise_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "allan_ci.hpp"

namespace allan {
namespace {

constexpr std::size_t kMaxReweightings = 50;
constexpr double kSettledRelativeChange = 1e-9;

// The power-law noise each term is in the rate series, for its EDF.
NoiseType noise_type_of(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return NoiseType::kWhitePm;
    case NoiseTerm::kWhite:
      return NoiseType::kWhiteFm;
    case NoiseTerm::kBiasInstability:
      return NoiseType::kFlickerFm;
    case NoiseTerm::kRateRandomWalk:
    case NoiseTerm::kRateRamp:  // deterministic; random-walk FM is its closest (fewest EDF)
                                // neighbour
      return NoiseType::kRandomWalkFm;
  }
  return NoiseType::kWhiteFm;
}

struct Point {
  double tau = 0.0;
  double avar = 0.0;
  std::size_t m = 0;
};

// Generalized least squares through the Cholesky factor of the points'
// covariance: L^-1 y and L^-1 A make the problem ordinary least squares.
class Whitening {
 public:
  explicit Whitening(const Eigen::MatrixXd& covariance) : llt_(covariance) {}
  Eigen::VectorXd solve(const Eigen::VectorXd& v) const { return llt_.matrixL().solve(v); }

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

struct Solution {
  std::array<double, kNoiseTermCount> coefficient{};  // Q^2, N^2, B^2, K^2, R^2
  std::array<double, kNoiseTermCount> variance{};     // of each coefficient
  double chi2 = std::numeric_limits<double>::infinity();
  std::size_t resolved = 0;
};

// Weighted least squares on the terms in `mask`; nullopt-like (chi2 = inf)
// when a coefficient is not positive or the columns are dependent.
Solution solve_subset(const std::vector<Point>& points, const Whitening& whitening, unsigned mask) {
  Solution s;
  std::vector<std::size_t> cols;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    if (mask & (1u << j)) cols.push_back(j);
  }
  const auto rows = static_cast<Eigen::Index>(points.size());
  Eigen::VectorXd y(rows);
  for (Eigen::Index k = 0; k < rows; ++k) y(k) = points[k].avar;
  y = whitening.solve(y);
  if (cols.empty()) {
    s.chi2 = y.squaredNorm();
    return s;
  }
  if (cols.size() > points.size()) return s;
  Eigen::MatrixXd a(rows, static_cast<Eigen::Index>(cols.size()));
  Eigen::VectorXd norm(static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const auto ci = static_cast<Eigen::Index>(c);
    for (Eigen::Index k = 0; k < rows; ++k) {
      a(k, ci) = term_basis(kNoiseTerms[cols[c]], points[k].tau);
    }
    a.col(ci) = whitening.solve(a.col(ci));
    // The bases span many decades over a curve (3/tau^2 against tau^2/2):
    // unit columns keep the factorization well conditioned.
    norm(ci) = a.col(ci).norm();
    a.col(ci) /= norm(ci);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < static_cast<Eigen::Index>(cols.size())) return s;
  const Eigen::VectorXd scaled = qr.solve(y);
  const Eigen::MatrixXd r =
      qr.matrixR().topLeftCorner(a.cols(), a.cols()).triangularView<Eigen::Upper>();
  // (A^T A)^-1 = P R^-1 R^-T P^T.
  const Eigen::MatrixXd r_inv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(a.cols(), a.cols()));
  const Eigen::MatrixXd cov_permuted = r_inv * r_inv.transpose();
  const Eigen::MatrixXd cov =
      qr.colsPermutation() * cov_permuted * qr.colsPermutation().transpose();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const auto ci = static_cast<Eigen::Index>(c);
    const double value = scaled(ci) / norm(ci);
    if (!(value > 0.0) || !std::isfinite(value)) return s;
    s.coefficient[cols[c]] = value;
    s.variance[cols[c]] = cov(ci, ci) / (norm(ci) * norm(ci));
  }
  s.chi2 = (a * scaled - y).squaredNorm();
  s.resolved = cols.size();
  return s;
}

// The exact non-negative least-squares solution: the best of the subsets
// whose unconstrained solutions are all positive (at most 2^5 = 32 small
// solves; a zero coefficient is a term left out).
Solution solve_non_negative(const std::vector<Point>& points, const Eigen::MatrixXd& covariance,
                            unsigned enabled_mask) {
  const Whitening whitening(covariance);
  Solution best;
  for (unsigned mask = 0; mask < (1u << kNoiseTermCount); ++mask) {
    if ((mask & ~enabled_mask) != 0) continue;
    Solution s = solve_subset(points, whitening, mask);
    if (s.chi2 < best.chi2) best = s;
  }
  return best;
}

double model_at(const std::array<double, kNoiseTermCount>& coefficient, double tau) {
  double sum = 0.0;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    sum += coefficient[j] * term_basis(kNoiseTerms[j], tau);
  }
  return sum;
}

std::size_t dominant_term(const std::array<double, kNoiseTermCount>& coefficient, double tau) {
  std::size_t best = kNoiseTermCount;
  double largest = 0.0;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    const double v = coefficient[j] * term_basis(kNoiseTerms[j], tau);
    if (v > largest) {
      largest = v;
      best = j;
    }
  }
  return best;
}

// Covariance of the points' AVAR estimates under the given model: each
// point's variance AVAR^2 (2 / EDF + e^2), and between points the
// correlation of estimates that share samples, rho^|log2(tau_k / tau_l)|.
Eigen::MatrixXd point_covariance(const std::vector<Point>& points, std::size_t n_phase,
                                 const std::array<double, kNoiseTermCount>* model,
                                 const FitOptions& options) {
  const double model_error = options.model_error;
  std::vector<double> sigma(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Point& p = points[k];
    double avar = p.avar;
    NoiseType noise = NoiseType::kWhiteFm;
    if (model != nullptr) {
      const double fitted = model_at(*model, p.tau);
      if (fitted > 0.0) avar = fitted;
      const std::size_t dominant = dominant_term(*model, p.tau);
      if (dominant < kNoiseTermCount) noise = noise_type_of(kNoiseTerms[dominant]);
    }
    double edf = edf_simple(n_phase, p.m, noise);
    // The simple formulas leave their range at the last taus of a record.
    if (!(std::isfinite(edf) && edf >= 1.0)) edf = 1.0;
    sigma[k] = avar * std::sqrt(2.0 / edf + model_error * model_error);
  }
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd cov(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index l = 0; l < n; ++l) {
      const double octaves = std::abs(std::log2(points[k].tau / points[l].tau));
      cov(k, l) = sigma[k] * sigma[l] * std::pow(options.octave_correlation, octaves);
    }
  }
  return cov;
}

}  // namespace

double term_basis(NoiseTerm term, double tau) {
  switch (term) {
    case NoiseTerm::kQuantization:
      return 3.0 / (tau * tau);
    case NoiseTerm::kWhite:
      return 1.0 / tau;
    case NoiseTerm::kBiasInstability:
      return 2.0 * std::numbers::ln2 / std::numbers::pi;
    case NoiseTerm::kRateRandomWalk:
      return tau / 3.0;
    case NoiseTerm::kRateRamp:
      return tau * tau / 2.0;
  }
  return 0.0;
}

const char* term_symbol(NoiseTerm term) {
  static constexpr const char* kSymbols[] = {"Q", "N", "B", "K", "R"};
  return kSymbols[static_cast<std::size_t>(term)];
}

const char* term_key(NoiseTerm term) {
  static constexpr const char* kKeys[] = {"quantization", "white_noise", "bias_instability",
                                          "rate_random_walk", "rate_ramp"};
  return kKeys[static_cast<std::size_t>(term)];
}

const char* term_formula(NoiseTerm term) {
  static constexpr const char* kFormulas[] = {"AVAR = 3 Q^2 / tau^2", "AVAR = N^2 / tau",
                                              "AVAR = (2 ln 2 / pi) B^2", "AVAR = K^2 tau / 3",
                                              "AVAR = R^2 tau^2 / 2"};
  return kFormulas[static_cast<std::size_t>(term)];
}

double NoiseFit::term_avar(NoiseTerm t, double tau) const {
  const double v = term(t).value;
  return v * v * term_basis(t, tau);
}

double NoiseFit::model_avar(double tau) const {
  double sum = 0.0;
  for (NoiseTerm t : kNoiseTerms) sum += term_avar(t, tau);
  return sum;
}

NoiseFit fit_noise_model(const Curve& curve, const FitOptions& options) {
  unsigned enabled_mask = 0;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    if (options.enabled[j]) enabled_mask |= 1u << j;
  }
  if (enabled_mask == 0) throw std::invalid_argument("noise fit: no term is enabled");

  NoiseFit fit;
  fit.model_adev.assign(curve.points.size(), 0.0);
  std::vector<Point> points;
  std::vector<std::size_t> curve_index;
  for (std::size_t k = 0; k < curve.points.size(); ++k) {
    const CurvePoint& p = curve.points[k];
    if (p.adev > 0.0 && std::isfinite(p.adev)) {
      points.push_back({p.tau, p.adev * p.adev, p.m});
      curve_index.push_back(k);
    }
  }
  fit.points = points.size();
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    FittedTerm& t = fit.terms[j];
    t.enabled = options.enabled[j];
    double bound = std::numeric_limits<double>::infinity();
    for (const CurvePoint& p : curve.points) {
      if (std::isfinite(p.adev_hi)) {
        bound = std::min(bound, p.adev_hi * std::sqrt(1.0 / term_basis(kNoiseTerms[j], p.tau)));
      }
    }
    t.upper_bound = bound;
  }
  if (points.empty()) return fit;

  const std::size_t n_phase = curve.n + 1;
  Solution s =
      solve_non_negative(points, point_covariance(points, n_phase, nullptr, options), enabled_mask);
  int iterations = 1;
  for (; iterations < static_cast<int>(kMaxReweightings); ++iterations) {
    const Solution next = solve_non_negative(
        points, point_covariance(points, n_phase, &s.coefficient, options), enabled_mask);
    double change = 0.0;
    for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
      const double scale = std::max(next.coefficient[j], s.coefficient[j]);
      if (scale > 0.0) {
        change = std::max(change, std::abs(next.coefficient[j] - s.coefficient[j]) / scale);
      }
    }
    s = next;
    if (change < kSettledRelativeChange) break;
  }
  fit.iterations = iterations;
  fit.chi2 = s.chi2;
  fit.dof = points.size() > s.resolved ? points.size() - s.resolved : 0;
  fit.reduced_chi2 = fit.dof > 0 ? s.chi2 / static_cast<double>(fit.dof) : 0.0;
  fit.errors_scaled = fit.reduced_chi2 > 1.0;
  const double error_scale = fit.errors_scaled ? fit.reduced_chi2 : 1.0;
  for (std::size_t j = 0; j < kNoiseTermCount; ++j) {
    FittedTerm& t = fit.terms[j];
    if (!(s.coefficient[j] > 0.0)) continue;
    t.resolved = true;
    // A resolved term has its standard error; the bound of the term alone
    // against the curve says nothing about it (the fit may well exceed it at
    // a first point bent by the sensor's anti-alias filter).
    t.upper_bound = std::numeric_limits<double>::quiet_NaN();
    t.value = std::sqrt(s.coefficient[j]);
    t.std_error = std::sqrt(s.variance[j] * error_scale) / (2.0 * t.value);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    fit.model_adev[curve_index[k]] = std::sqrt(model_at(s.coefficient, points[k].tau));
    const std::size_t d = dominant_term(s.coefficient, points[k].tau);
    if (d == kNoiseTermCount) continue;
    FittedTerm& t = fit.terms[d];
    if (t.dominant_points++ == 0) t.dominant_tau_first = points[k].tau;
    t.dominant_tau_last = points[k].tau;
  }
  return fit;
}

}  // namespace allan
