#include "allan_curve.hpp"

#include <cmath>

namespace allan {

namespace {

Curve curve_of(const PhaseSeries& phase, const std::vector<std::size_t>& factors, double fs,
               const CurveOptions& options) {
  Curve curve;
  curve.n = phase.samples();
  curve.sample_rate_hz = fs;
  curve.mean = phase.mean();
  curve.ci_method = describe_ci(options.ci, options.edf_noise, options.confidence);
  curve.confidence = options.ci == CiMethod::kChiSquared ? options.confidence : 0.0;
  curve.points.reserve(factors.size());
  for (std::size_t m : factors) {
    CurvePoint p;
    p.m = m;
    p.tau = static_cast<double>(m) / fs;
    p.terms = phase.terms(m);
    p.adev = std::sqrt(phase.avar(m));
    Interval ci;
    if (options.ci == CiMethod::kChiSquared) {
      p.edf = edf_simple(curve.n + 1, m, options.edf_noise);
      ci = chi2_interval(p.adev, p.edf, options.confidence);
    } else {
      ci = simple_interval(p.adev, p.terms);
    }
    p.adev_lo = ci.lo;
    p.adev_hi = ci.hi;
    curve.points.push_back(p);
  }
  return curve;
}

}  // namespace

Curve compute_curve(std::span<const double> y, double fs, const CurveOptions& options) {
  check_series(y, fs);
  const std::vector<std::size_t> factors = averaging_factors(options.grid, y.size(), fs);
  PhaseSeries phase;
  phase.load(y);
  return curve_of(phase, factors, fs, options);
}

Curve compute_curve(std::vector<double>&& y, double fs, const CurveOptions& options) {
  check_series(y, fs);
  const std::vector<std::size_t> factors = averaging_factors(options.grid, y.size(), fs);
  PhaseSeries phase;
  phase.adopt(std::move(y));
  return curve_of(phase, factors, fs, options);
}

}  // namespace allan
