#pragma once
// Turns a wrapping frame counter (N bits) into gaps: how many frames are
// missing and where. A counter that moves backwards or jumps by more than
// half its range is a reset or a repeat (the device restarted, a frame was
// sent twice), not a gap: it is counted separately and the detector
// re-locks on the new value. Gaps longer than 2^(N-1) frames therefore
// cannot be measured from the counter; use a wider counter for long outages.
#include <cstdint>
#include <optional>

namespace serial {

struct CounterStep {
  std::uint64_t missing = 0;   // frames lost just before this one (0 = contiguous)
  bool discontinuity = false;  // backwards jump / repeat / reset
};

class GapDetector {
 public:
  // bits = 0 disables detection (observe always reports contiguous).
  explicit GapDetector(unsigned bits);
  CounterStep observe(std::uint64_t counter);
  // Forget the last counter (the next value starts a new run).
  void reset() { last_.reset(); }
  unsigned bits() const { return bits_; }
  // The last counter seen, for checkpoints.
  std::optional<std::uint64_t> last() const { return last_; }
  void restore_last(std::optional<std::uint64_t> last) { last_ = last; }

 private:
  unsigned bits_;
  std::uint64_t mask_;
  std::optional<std::uint64_t> last_;
};

}  // namespace serial
