#pragma once
// AVX2 kernels of the lanes: up to kMaxLanes parameter points, four in the
// four doubles of each vector register and up to three registers stepped
// together (one register's chain of dependent operations, a division on
// it, leaves the core idle), running Filter<R>'s Chandrasekhar and
// steady-state steps operation for operation (the build never fuses a
// multiply and an add), so that each point's sums are the scalar filter's
// to the bit. Lane l is element l / G of register l % G; the spare
// elements repeat the first point and their results are dropped. Called
// only where have_avx2().
#include <cstddef>
#include <span>

#include "arma_filter_step.hpp"

namespace model_identifier::arma_filter::detail {

// True when this processor runs AVX2 (checked once).
bool have_avx2();

// The Riccati steps of f[0..count) (count <= kMaxLanes, all at their
// first step), four at a time, until each has converged, has settled
// (kSettled) or is at kRiccatiSteps or the end.
template <int R>
void riccati_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                  bool ones);

// The Chandrasekhar steps of f[0..count) (count <= kMaxLanes, all at the same step),
// until a point's gain is steady or the record ends.
template <int R>
void chandrasekhar_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y,
                        double shift, bool ones);

// The steady steps of f[0..count) (count <= kMaxLanes, all at the same step) to the end.
template <int R>
void steady_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                 bool ones);

// The augmented form's steps of f[0..count) (count <= kMaxLanes, all at
// their first step) to the end (arma_augmented_avx2.cpp).
template <int R>
void augmented_avx2(Filter<R>* const* f, std::size_t count, std::span<const double> y, double shift,
                    bool ones);

}  // namespace model_identifier::arma_filter::detail
