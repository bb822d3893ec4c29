#pragma once
// Allan deviation at octave averaging times (1, 2, 4, ... samples), kept up
// to date sample by sample at a fixed, small cost (two additions per sample
// on average) and constant memory, for a live view of the curve over what
// has arrived. Non-overlapping: each level compares consecutive blocks of
// 2^k samples, AVAR(2^k) = mean((a[i+1] - a[i])^2) / 2 (IEEE 952 eq. for
// the non-overlapping estimator). The allan_sink's result uses the
// overlapping estimator over every tau, which is tighter; this curve is
// for watching, not for reporting. Across a hole in the data (see
// break_continuity) nothing is compared.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace monitor {

class OctaveAllan {
 public:
  static constexpr std::size_t kLevels = 40;

  void add(double value);
  // Sample count per tau and the Allan deviation there, for each level with
  // at least `min_pairs` pairs of consecutive blocks.
  struct Point {
    std::uint64_t block_samples = 0;
    double adev = 0;
    std::uint64_t pairs = 0;
  };
  std::vector<Point> curve(std::uint64_t min_pairs) const;
  // The next sample does not follow the last one (samples were lost or
  // left out): blocks in progress are dropped, and no pair of blocks will
  // straddle the hole. What was accumulated stays.
  void break_continuity();

 private:
  void add_block(std::size_t level, double mean);

  struct Level {
    double squared_differences = 0;
    std::uint64_t pairs = 0;
    double previous = 0;
    bool has_previous = false;
    double unpaired = 0;  // a block waiting for its twin to form the next level
    bool has_unpaired = false;
  };
  std::array<Level, kLevels> levels_{};
};

}  // namespace monitor
