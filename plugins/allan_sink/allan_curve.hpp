#pragma once
// The Allan deviation curve of one stream: ADEV, number of terms and
// confidence interval per tau. Ties the estimator (allan.hpp) to the
// interval (allan_ci.hpp).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "allan.hpp"
#include "allan_ci.hpp"

namespace allan {

struct CurveOptions {
  TauGrid grid;
  CiMethod ci = CiMethod::kChiSquared;
  NoiseType edf_noise = NoiseType::kWhiteFm;  // noise type assumed for the EDF
  double confidence = kOneSigmaConfidence;
};

struct CurvePoint {
  double tau = 0.0;       // seconds, m / fs
  std::size_t m = 0;      // averaging factor
  std::size_t terms = 0;  // overlapping second differences averaged
  double adev = 0.0;
  double adev_lo = 0.0;
  double adev_hi = 0.0;
  double edf = 0.0;  // 0 for the simple interval
};

struct Curve {
  std::size_t n = 0;  // samples
  double sample_rate_hz = 0.0;
  double mean = 0.0;        // removed before integration (ADEV ignores it)
  std::string ci_method;    // describe_ci(...)
  double confidence = 0.0;  // 0 for the simple interval
  std::vector<CurvePoint> points;
};

// Validates the series (check_series) and computes the curve. Throws
// std::invalid_argument on bad input.
Curve compute_curve(std::span<const double> y, double fs, const CurveOptions& options);
// The same, consuming the samples: their storage becomes the integrated
// series, so the record is held once (what a long multi-channel record needs).
Curve compute_curve(std::vector<double>&& y, double fs, const CurveOptions& options);

}  // namespace allan
