#pragma once
// What the live view shows of one stream, in two parts that the monitor
// keeps on different threads so the graph never waits for the second:
//   StreamCounts    per batch, a few operations whatever its size, on the
//                   graph's thread: samples, batches, nominal and measured
//                   rate, gaps in the sample index, arrival latency. Exact:
//                   every batch is counted.
//   StreamAnalysis  per sample, on the monitor's own low-priority thread:
//                   min/max/mean of the last seconds, values stuck at a
//                   rail, a decimated trace for the time plot, an octave
//                   Allan curve. Over the batches that thread reached: when
//                   it falls behind, batches are left out of it (counted
//                   and shown as such), never out of the graph.
// Both are copyable, so a snapshot is taken under a short lock and
// formatted outside it.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "octave_allan.hpp"

namespace monitor {

struct StreamSettings {
  std::string name;
  bool network = false;               // timestamps are the sender's host clock: show latency
  double window_s = 10;               // "last seconds" of min/max/mean and of the trace
  std::size_t plot_points = 400;      // trace points kept (each holds a min and a max)
  std::uint64_t saturation_run = 10;  // identical samples at the extreme that count as stuck
  std::size_t max_gap_ranges = 20;    // most recent gap ranges kept (all are counted)
  std::size_t plot_channels = 3;      // channels drawn (all get statistics)
};

struct BatchView {
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
  double sample_rate_hz = 0;
  std::uint32_t channels = 1;
  std::span<const double> values;  // samples x channels, row-major
  const std::string* unit = nullptr;
  const std::string* label = nullptr;
  std::size_t samples() const { return channels == 0 ? 0 : values.size() / channels; }
};

// The host's monotonic clock (CLOCK_MONOTONIC, as live sources stamp
// batches), in nanoseconds: what arrival times are measured with.
std::int64_t monotonic_ns();

// The window a stream's figures cover, in samples: window_s at the nominal
// rate, or 1000 samples when the stream has none.
std::uint64_t window_samples(const StreamSettings& settings, double sample_rate_hz);

class StreamCounts {
 public:
  explicit StreamCounts(StreamSettings settings) : settings_(std::move(settings)) {}
  // `arrival_ns`: the host's monotonic clock when the batch arrived.
  void add(const BatchView& batch, std::int64_t arrival_ns);
  void end() { ended_ = true; }
  // A batch the analysis thread could not take (it held the hand-over).
  void skip_analysis(std::size_t samples) { analysis_skipped_ += samples; }
  std::uint64_t analysis_skipped() const { return analysis_skipped_; }
  // The stream's figures so far, into `j`.
  void describe(nlohmann::json& j, std::int64_t now_ns) const;
  bool started() const { return started_; }

 private:
  struct Gap {
    std::uint64_t first = 0;
    std::uint64_t last = 0;
  };
  void track_latency(const BatchView& batch, std::int64_t arrival_ns);

  StreamSettings settings_;
  bool started_ = false;
  bool ended_ = false;
  std::string unit_, label_;
  std::uint32_t channels_ = 0;
  double nominal_rate_hz_ = 0;
  std::uint64_t samples_ = 0, batches_ = 0;
  std::uint64_t next_index_ = 0;
  std::uint64_t gaps_ = 0, missing_ = 0, repeats_ = 0;
  std::deque<Gap> gap_ranges_;
  std::deque<std::pair<std::int64_t, std::uint64_t>> arrivals_;  // (arrival ns, samples so far)
  std::int64_t last_arrival_ns_ = 0;
  std::vector<double> latency_us_;  // ring of the most recent batches
  std::size_t latency_next_ = 0;
  std::uint64_t latency_rejected_ = 0;
  std::uint64_t analysis_skipped_ = 0;
};

class StreamAnalysis {
 public:
  explicit StreamAnalysis(StreamSettings settings) : settings_(std::move(settings)) {}
  // Batches in index order; one that does not follow the previous one
  // (a gap, or batches the analysis never got) breaks the runs that
  // saturation and the Allan curve follow, so none straddles a hole.
  void add(const BatchView& batch);
  void describe(nlohmann::json& j) const;

 private:
  struct Summary {  // a slice of the window: about 1/50 of it
    std::uint64_t samples = 0;
    std::vector<double> min, max, sum;
  };
  struct Rail {  // per channel
    double all_min = 0, all_max = 0;
    double run_value = 0;
    std::uint64_t run_length = 0;
    std::uint64_t stuck_samples = 0;  // samples in runs at a rail that reached saturation_run
    std::uint64_t longest = 0;
    double stuck_value = 0;
  };

  void start(const BatchView& batch);
  void add_to_window(const BatchView& batch);
  void add_to_trace(const BatchView& batch);
  void track_rails(const BatchView& batch);

  StreamSettings settings_;
  bool started_ = false;
  std::uint32_t channels_ = 0;
  std::size_t drawn_ = 0;  // channels in the trace
  double rate_hz_ = 0;
  std::uint64_t window_ = 1;
  std::uint64_t analysed_ = 0;
  std::uint64_t next_index_ = 0;
  std::deque<Summary> slices_;
  std::uint64_t slices_held_ = 0;
  // The trace: a ring of plot_points points; per point its first index and,
  // per drawn channel, min and max.
  std::uint64_t bucket_size_ = 1;
  std::uint64_t bucket_filled_ = 0;
  std::size_t points_ = 0;  // points in the ring
  std::size_t newest_ = 0;  // ring position of the point being filled
  std::vector<std::uint64_t> point_index_;
  std::vector<double> point_min_, point_max_;  // plot_points x drawn
  std::vector<Rail> rails_;
  OctaveAllan allan_;
};

}  // namespace monitor
