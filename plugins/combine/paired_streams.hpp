#pragma once
// Pairs two sample streams that must be sample-aligned (same rate, same
// first index, same channel count, same length) and combines them sample by
// sample. Whichever side runs ahead is buffered until the other catches up;
// any misalignment is an AlignmentError that names both sides' values.
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace combine {

enum class Mode { kSum, kDifference };  // a + b, a - b

class AlignmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PairedStreams {
 public:
  explicit PairedStreams(Mode mode, std::string name_a = "a", std::string name_b = "b");

  // Appends a run of samples of side 0 (a) or 1 (b); values are interleaved
  // by channel. Throws AlignmentError when the run does not continue its
  // side, or differs from the other side in rate, channels or first index.
  // channels >= 1, as in every batch the engine delivers.
  void push(int side, std::uint64_t first_index, double sample_rate_hz, unsigned channels,
            std::span<const double> values);

  // Combined samples that both sides have delivered, appended to `out`
  // (cleared first); returns the stream index of the first one.
  std::uint64_t take(std::vector<double>& out);

  // Side has ended; throws AlignmentError when the sides' lengths differ
  // (checked as soon as it is certain).
  void end(int side);

  std::size_t buffered(int side) const { return pending_[side].size(); }
  std::uint64_t samples(int side) const { return received_[side]; }

 private:
  void check_lengths() const;

  Mode mode_;
  std::string names_[2];
  std::optional<double> rate_;
  std::optional<unsigned> channels_;
  std::optional<std::uint64_t> first_[2];
  std::uint64_t received_[2] = {0, 0};  // samples
  bool ended_[2] = {false, false};
  std::deque<double> pending_[2];  // values not yet combined
  std::uint64_t next_out_ = 0;     // stream index of the next combined sample
};

}  // namespace combine
