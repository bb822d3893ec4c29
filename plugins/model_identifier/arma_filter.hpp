#pragma once
// The Kalman filter of an ARMA model in Harvey's state-space form, run on
// several parameter points at once (internal to ArmaLikelihood; see
// arma_likelihood.hpp for the model).
//
// Why several at once: along the record each filter is one long chain of
// dependent operations (the Chandrasekhar step has a division on it), so a
// single filter leaves most of the core idle. The probes of a
// finite-difference gradient are independent filters over the same
// samples; interleaving them step by step lets their chains overlap. Each point's arithmetic is the
// same, in the same order, whatever the number of points run beside it, so its sums are the same to
// the bit.
#include <cstddef>
#include <span>

#include "arma_likelihood.hpp"

namespace model_identifier::arma_filter {

constexpr int kMaxState = kMaxArmaOrder + 1;
// Points one run_filters call takes: three AVX2 vectors of four (the 2k
// probes of a gradient of up to six parameters).
constexpr int kMaxLanes = 12;

// Companion transition (phi in the first column, ones on the superdiagonal)
// and selection vector of Harvey's ARMA form; unused entries are zero.
struct System {
  int r = 1;
  double phi[kMaxState] = {};
  double sel[kMaxState] = {};
  // Variance of white noise added to the measurement, relative to the
  // innovation variance (0 for an ARMA model; r / q for AR(p) + noise).
  double noise = 0;
};

System make_system(std::span<const double> phi, std::span<const double> theta);

// Of doubles, or of dual numbers (arma_tangent_filter.hpp).
template <class S>
struct SumsOf {
  S syy = 0;   // sum v_y^2 / F
  S sy1 = 0;   // sum v_y v_1 / F   (v_1: innovations of a series of ones)
  S s11 = 0;   // sum v_1^2 / F
  S logf = 0;  // sum log F
};
using Sums = SumsOf<double>;

// Runs the filter (sigma^2 = 1) of each of systems[0..count) on y - shift,
// and on a series of ones when `ones` (for the GLS mean); count is 1 to
// kMaxLanes and every system has the same r. With count == 1, raw and
// fvals (when not null) receive the innovations and their variances F_t;
// those are always the Kalman filter's, step by step, where the sums of a
// point whose gain would not converge come from the augmented form
// (arma_initial_state.hpp): the same density, to rounding.
void run_filters(const System* systems, int count, std::span<const double> y, double shift,
                 bool ones, Sums* out, double* raw = nullptr, double* fvals = nullptr);

// Whether the AVX2 kernels may run where the processor has them (default
// true); false runs the scalar lanes, which give the same bits: for tests
// of the path a processor without AVX2 takes.
void allow_vector_kernels(bool allowed);

// Whether filters whose gain would not converge within the record may run
// the augmented form (arma_initial_state.hpp; default true); false runs
// the Chandrasekhar steps there: for tests that hold one against the other.
void allow_augmented_form(bool allowed);

}  // namespace model_identifier::arma_filter
