#include "allan_ci.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace allan {

NoiseType parse_noise_type(const std::string& text) {
  if (text == "wpm") return NoiseType::kWhitePm;
  if (text == "fpm") return NoiseType::kFlickerPm;
  if (text == "wfm") return NoiseType::kWhiteFm;
  if (text == "ffm") return NoiseType::kFlickerFm;
  if (text == "rwfm") return NoiseType::kRandomWalkFm;
  throw std::invalid_argument("noise type: expected wpm, fpm, wfm, ffm or rwfm, got '" + text +
                              "'");
}

const char* to_string(NoiseType noise) {
  switch (noise) {
    case NoiseType::kWhitePm:
      return "white PM";
    case NoiseType::kFlickerPm:
      return "flicker PM";
    case NoiseType::kWhiteFm:
      return "white FM";
    case NoiseType::kFlickerFm:
      return "flicker FM";
    case NoiseType::kRandomWalkFm:
      return "random-walk FM";
  }
  return "?";
}

CiMethod parse_ci_method(const std::string& text) {
  if (text == "chi2") return CiMethod::kChiSquared;
  if (text == "simple") return CiMethod::kSimple;
  throw std::invalid_argument("ci: expected chi2 or simple, got '" + text + "'");
}

double edf_simple(std::size_t n_phase, std::size_t m_int, NoiseType noise) {
  const double n = static_cast<double>(n_phase);
  const double m = static_cast<double>(m_int);
  switch (noise) {
    case NoiseType::kWhitePm:
      return (n + 1.0) * (n - 2.0 * m) / (2.0 * (n - m));
    case NoiseType::kFlickerPm:
      return std::exp(
          std::sqrt(std::log((n - 1.0) / (2.0 * m)) * std::log((2.0 * m + 1.0) * (n - 1.0) / 4.0)));
    case NoiseType::kWhiteFm:
      return (3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * (4.0 * m * m) /
             (4.0 * m * m + 5.0);
    case NoiseType::kFlickerFm:
      if (m_int == 1) return 2.0 * (n - 2.0) * (n - 2.0) / (2.3 * n - 4.9);
      return 5.0 * n * n / (4.0 * m * (n + 3.0 * m));
    case NoiseType::kRandomWalkFm:
      return (n - 2.0) / (m * (n - 3.0) * (n - 3.0)) *
             ((n - 1.0) * (n - 1.0) - 3.0 * m * (n - 1.0) + 4.0 * m * m);
  }
  return n - 1.0;
}

Interval chi2_interval(double dev, double edf, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("confidence must be in (0, 1), got " + std::to_string(confidence));
  }
  // The simple EDF formulas can leave their range at the last taus of a
  // short record (e.g. flicker PM with m near N/2); an interval that says
  // "unknown" is more honest than a NaN or a crash.
  if (!(std::isfinite(edf) && edf > 0.0)) return {0.0, std::numeric_limits<double>::infinity()};
  const boost::math::chi_squared dist(edf);
  const double tail = (1.0 - confidence) / 2.0;
  const double chi2_lo = boost::math::quantile(dist, tail);
  const double chi2_hi = boost::math::quantile(dist, 1.0 - tail);
  return {dev * std::sqrt(edf / chi2_hi), dev * std::sqrt(edf / chi2_lo)};
}

Interval simple_interval(double dev, std::size_t terms) {
  const double rel = 1.0 / std::sqrt(static_cast<double>(terms));
  return {std::max(0.0, dev * (1.0 - rel)), dev * (1.0 + rel)};
}

std::string describe_ci(CiMethod method, NoiseType noise, double confidence) {
  char text[200];
  if (method == CiMethod::kSimple) {
    std::snprintf(text, sizeof text, "simple: adev*(1 -/+ 1/sqrt(terms))");
  } else {
    std::snprintf(text, sizeof text,
                  "chi-squared %.2f %%, EDF: NIST SP 1065 Table 5 simple formula for %s noise",
                  confidence * 100.0, to_string(noise));
  }
  return text;
}

}  // namespace allan
