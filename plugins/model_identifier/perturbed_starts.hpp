#pragma once
// Restarts for the ARMA likelihoods known to be multi-modal. Two shapes
// of optimum leave another maximum nearby that a local search from it
// cannot see:
// - an AR and an MA root that nearly cancel: the likelihood is almost flat
//   along the line where the pair moves together, and has maxima at
//   several places on it (or where the pair is gone);
// - a root near the unit circle: the surface folds there (the optimum of a
//   near-unit-root fit and one with that root well inside are both local
//   maxima).
// For such an optimum the restarts are the same polynomials with the pair
// moved to 0 (removed) and reflected to the opposite side, or with the
// root pulled inside, to modulus 0.9, and pushed towards the circle, to a
// tenth of its distance from it. Deterministic, so a fit is reproducible.
#include <span>
#include <vector>

namespace model_identifier {

struct ArmaStart {
  std::vector<double> ar, ma;
  const char* label;
};

// An AR and an MA inverse root within this distance nearly cancel.
constexpr double kCancellingDistance = 0.1;
// An inverse root of at least this modulus is near the unit circle.
constexpr double kNearUnitCircle = 0.98;

// The restarts for the optimum (ar, ma), phi and theta as in ArmaFit;
// empty when it has neither shape. Every start is stationary and
// invertible.
std::vector<ArmaStart> perturbed_starts(std::span<const double> ar, std::span<const double> ma);

}  // namespace model_identifier
