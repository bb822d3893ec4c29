#pragma once
// Overlapping Allan deviation (allantools' `oadev`, NIST SP 1065 eq. 11) of
// a rate series y_i sampled at fs: an accelerometer's acceleration plays the
// role of a clock's fractional frequency. Framework-free: plain spans.
//
// The series is integrated once into its "phase" (prefix sums of the
// centered samples, compensated summation) so every averaging factor m costs
// one O(N) pass of second differences; the octave grid is O(N log N).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace allan {

enum class GridKind {
  kOctave,             // m = 1, 2, 4, ... (default, allantools "octave")
  kDecade,             // m = 1, 2, 4, 10, 20, 40, ... (allantools/Stable32 "decade")
  kAll,                // every m from 1 to N/2 (O(N^2): refused above kMaxSamplesForAll)
  kExplicitSeconds,    // the given taus in seconds, rounded to whole samples
  kExplicitMultiples,  // the given taus as multiples of tau0 = 1/fs
};

struct TauGrid {
  GridKind kind = GridKind::kOctave;
  std::vector<double> values;  // only for the explicit kinds
};

// "octave" | "decade" | "all" | "list" -> kind; throws std::invalid_argument otherwise.
GridKind parse_grid_kind(const std::string& text);

// The "all" grid costs about N^2/4 operations; beyond this many samples it
// would take minutes, so it is refused with a message pointing to octave.
inline constexpr std::size_t kMaxSamplesForAll = 262144;

// Sorted, unique averaging factors m in [1, floor(n/2)] for n rate samples
// (each m leaves at least one overlapping term). Explicit taus that round to
// m outside that range are dropped; throws std::invalid_argument when the
// grid ends up empty or a value is not positive and finite.
std::vector<std::size_t> averaging_factors(const TauGrid& grid, std::size_t n, double fs);

// Throws std::invalid_argument naming the first bad sample (NaN or Inf) or
// a record shorter than 3 samples, and a rate that is not positive/finite.
void check_series(std::span<const double> y, double fs);

// Integrated, centered series reused for every tau. load() allocates once;
// avar() allocates nothing.
class PhaseSeries {
 public:
  void load(std::span<const double> y);
  // The same, taking over the samples' storage (no second copy of the record).
  void adopt(std::vector<double>&& y);
  // Overlapping Allan variance at averaging factor m (1 <= m <= n/2).
  double avar(std::size_t m) const;
  // Number of overlapping second differences at m: N_phase - 2m = n + 1 - 2m.
  std::size_t terms(std::size_t m) const { return phase_.size() - 2 * m; }
  std::size_t samples() const { return phase_.empty() ? 0 : phase_.size() - 1; }
  double mean() const { return mean_; }

 private:
  // phase_[k] = sum_{i<k} (y_i - mean); tau0 cancels out of the variance.
  std::vector<double> phase_;
  double mean_ = 0.0;
};

}  // namespace allan
