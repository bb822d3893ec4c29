#include "octave_allan.hpp"

#include <cmath>

namespace monitor {

void OctaveAllan::add(double value) { add_block(0, value); }

void OctaveAllan::add_block(std::size_t level, double mean) {
  // Iterative, not recursive: a block completes at most one block per level.
  while (level < kLevels) {
    Level& l = levels_[level];
    if (l.has_previous) {
      const double d = mean - l.previous;
      l.squared_differences += d * d;
      ++l.pairs;
    }
    l.previous = mean;
    l.has_previous = true;
    if (!l.has_unpaired) {
      l.unpaired = mean;
      l.has_unpaired = true;
      return;
    }
    mean = 0.5 * (l.unpaired + mean);
    l.has_unpaired = false;
    ++level;
  }
}

void OctaveAllan::break_continuity() {
  for (Level& l : levels_) {
    l.has_previous = false;
    l.has_unpaired = false;
  }
}

std::vector<OctaveAllan::Point> OctaveAllan::curve(std::uint64_t min_pairs) const {
  std::vector<Point> points;
  for (std::size_t k = 0; k < kLevels; ++k) {
    const Level& l = levels_[k];
    if (l.pairs < min_pairs || l.pairs == 0) break;
    points.push_back({std::uint64_t{1} << k,
                      std::sqrt(0.5 * l.squared_differences / static_cast<double>(l.pairs)),
                      l.pairs});
  }
  return points;
}

}  // namespace monitor
