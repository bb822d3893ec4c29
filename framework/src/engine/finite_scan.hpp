#pragma once
// The engine's check that a node emitted only finite values: one pass over
// the batch that vectorizes (x - x is +0 for every finite x and NaN
// otherwise, so an OR of its bits is zero exactly when all are finite; a
// test of each value with std::isfinite stays scalar), and the search for
// the first culprit only once the pass has found one.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace driftflow {

inline bool all_finite(std::span<const double> values) {
  std::uint64_t bits = 0;
  for (const double v : values) bits |= std::bit_cast<std::uint64_t>(v - v);
  return bits == 0;
}

// Position of the first non-finite value, or values.size() when there is none.
inline std::size_t first_non_finite(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) return i;
  }
  return values.size();
}

}  // namespace driftflow
