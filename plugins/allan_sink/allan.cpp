#include "allan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "driftflow/text.hpp"

namespace allan {

GridKind parse_grid_kind(const std::string& text) {
  if (text == "octave") return GridKind::kOctave;
  if (text == "decade") return GridKind::kDecade;
  if (text == "all") return GridKind::kAll;
  if (text == "list") return GridKind::kExplicitSeconds;
  throw std::invalid_argument("tau grid: expected octave, decade, all or list, got '" + text + "'");
}

void check_series(std::span<const double> y, double fs) {
  if (!(std::isfinite(fs) && fs > 0.0)) {
    throw std::invalid_argument("sample rate must be positive and finite, got " +
                                std::to_string(fs) + " Hz");
  }
  if (y.size() < 3) {
    throw std::invalid_argument("Allan deviation needs at least 3 samples, got " +
                                std::to_string(y.size()));
  }
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(y[i])) {
      throw std::invalid_argument("sample " + std::to_string(i) + " is " +
                                  (std::isnan(y[i]) ? "NaN" : "infinite") +
                                  "; remove or interpolate it before the Allan sink");
    }
  }
}

std::vector<std::size_t> averaging_factors(const TauGrid& grid, std::size_t n, double fs) {
  const std::size_t max_m = n / 2;
  std::vector<std::size_t> m;
  switch (grid.kind) {
    case GridKind::kOctave:
      for (std::size_t k = 1; k <= max_m; k *= 2) m.push_back(k);
      break;
    case GridKind::kDecade:
      for (std::size_t dec = 1; dec <= max_m; dec *= 10) {
        for (std::size_t f : {1u, 2u, 4u}) {
          if (f * dec <= max_m) m.push_back(f * dec);
        }
      }
      break;
    case GridKind::kAll:
      if (n > kMaxSamplesForAll) {
        throw std::invalid_argument("tau grid 'all' is O(N^2) and refused above " +
                                    std::to_string(kMaxSamplesForAll) + " samples (got " +
                                    std::to_string(n) + "); use octave, decade or a list");
      }
      for (std::size_t k = 1; k <= max_m; ++k) m.push_back(k);
      break;
    case GridKind::kExplicitSeconds:
    case GridKind::kExplicitMultiples: {
      if (grid.values.empty()) throw std::invalid_argument("tau list is empty");
      const double scale = grid.kind == GridKind::kExplicitSeconds ? fs : 1.0;
      for (double tau : grid.values) {
        if (!(std::isfinite(tau) && tau > 0.0)) {
          throw std::invalid_argument("tau list: values must be positive and finite, got " +
                                      driftflow::shortest_text(tau));
        }
        const double k = std::round(tau * scale);
        if (k >= 1.0 && k <= static_cast<double>(max_m)) m.push_back(static_cast<std::size_t>(k));
      }
      std::sort(m.begin(), m.end());
      m.erase(std::unique(m.begin(), m.end()), m.end());
      break;
    }
  }
  if (m.empty()) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "no tau of the grid fits %zu samples (largest usable tau is %g s)", n,
                  static_cast<double>(max_m) / fs);
    throw std::invalid_argument(text);
  }
  return m;
}

void PhaseSeries::load(std::span<const double> y) {
  std::vector<double> copy;
  copy.reserve(y.size() + 1);  // room for the phase's extra point
  copy.assign(y.begin(), y.end());
  adopt(std::move(copy));
}

void PhaseSeries::adopt(std::vector<double>&& y) {
  // Centering first keeps the integrated series small (a -9.8 m/s^2 offset
  // over 10^7 samples would otherwise cost ~7 digits in the differences);
  // the Allan variance ignores a constant rate, so nothing else changes.
  double sum = 0.0, comp = 0.0;
  for (double v : y) {  // Neumaier summation for the mean
    const double t = sum + v;
    comp += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  const std::size_t n = y.size();
  mean_ = n == 0 ? 0.0 : (sum + comp) / static_cast<double>(n);
  // The phase takes over the samples' storage: phase_[k+1] overwrites y_k
  // once y_k has been read, so a long record is held once, not twice.
  phase_ = std::move(y);
  phase_.push_back(0.0);
  double next = phase_[0];
  phase_[0] = 0.0;
  double acc = 0.0, c = 0.0;  // Kahan: the phase of a long record is a long sum
  for (std::size_t i = 0; i < n; ++i) {
    const double yi = next;
    next = phase_[i + 1];
    const double v = (yi - mean_) - c;
    const double t = acc + v;
    c = (t - acc) - v;
    acc = t;
    phase_[i + 1] = acc;
  }
}

double PhaseSeries::avar(std::size_t m) const {
  const std::size_t count = terms(m);
  const double* x = phase_.data();
  // Four partial sums: breaks the add dependency chain so the loop runs at
  // memory speed, and sums pairwise-ish for accuracy.
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    const double d0 = (x[i + 2 * m] - x[i + m]) - (x[i + m] - x[i]);
    const double d1 = (x[i + 1 + 2 * m] - x[i + 1 + m]) - (x[i + 1 + m] - x[i + 1]);
    const double d2 = (x[i + 2 + 2 * m] - x[i + 2 + m]) - (x[i + 2 + m] - x[i + 2]);
    const double d3 = (x[i + 3 + 2 * m] - x[i + 3 + m]) - (x[i + 3 + m] - x[i + 3]);
    s0 += d0 * d0;
    s1 += d1 * d1;
    s2 += d2 * d2;
    s3 += d3 * d3;
  }
  for (; i < count; ++i) {
    const double d = (x[i + 2 * m] - x[i + m]) - (x[i + m] - x[i]);
    s0 += d * d;
  }
  const double md = static_cast<double>(m);
  // Phase differences are sums of y; dividing by m gives mean differences:
  // AVAR = <(ybar_{k+1} - ybar_k)^2> / 2.
  return ((s0 + s1) + (s2 + s3)) / (2.0 * md * md * static_cast<double>(count));
}

}  // namespace allan
