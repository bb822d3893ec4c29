#pragma once
// Turns parsed frames into batches of samples: gives every sample its
// stream index and timestamp, reports gaps, and decides when a batch goes
// out (full, or its oldest sample has waited max_latency).
//
// Stream index: the index a sample would have if nothing were lost. A gap
// of k frames advances the index by k, and the batch in progress is sent
// first, so every batch is contiguous and the next one's first_index shows
// the jump. Nothing is interpolated: a lost sample stays lost, visibly.
//
// Timestamps (CLOCK_MONOTONIC ns):
//   host:    reception time of the read() that completed the batch's first frame
//   counter: time of the stream's first frame + index / rate (re-anchored
//            on the host clock after a counter reset or a reconnect without counter)
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "frame_parser.hpp"
#include "gap_detector.hpp"

namespace driftflow {
class StateWriter;
class StateReader;
}  // namespace driftflow

namespace serial {

enum class TimestampMode { kHost, kCounter };

struct Gap {
  std::uint64_t index = 0;    // stream index of the first missing sample
  std::uint64_t missing = 0;  // samples missing
  bool estimated = false;     // from the host clock (no usable counter), not counted
  std::string cause;          // "counter" or "reconnect"
};

struct AssemblerConfig {
  std::size_t channels = 1;
  std::size_t batch_size = 100;  // samples
  std::int64_t max_latency_ns = 100'000'000;
  double sample_rate_hz = 100;
  TimestampMode timestamps = TimestampMode::kHost;
  unsigned counter_bits = 0;             // 0: the framing has no counter
  std::size_t max_recorded_gaps = 1000;  // gaps beyond this are counted, not listed
};

struct GapStats {
  std::uint64_t gaps = 0;             // gap events
  std::uint64_t missing_samples = 0;  // sum of Gap::missing
  std::uint64_t counter_discontinuities = 0;
  std::uint64_t samples_out = 0;
  std::vector<Gap> recorded;
};

struct BatchView {
  std::span<const double> values;  // interleaved, channels per sample
  std::size_t channels = 1;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
};

class BatchHandler {
 public:
  virtual ~BatchHandler() = default;
  virtual void on_batch(const BatchView& batch) = 0;
  virtual void on_gap(const Gap& /*gap*/) {}
  // Something a person watching should know (reconnects, end of stream).
  virtual void on_notice(const std::string& /*line*/) {}
};

class SampleAssembler final : public FrameSink {
 public:
  SampleAssembler(AssemblerConfig config, BatchHandler& handler);

  // Reception time of the bytes about to be parsed.
  void set_receive_time(std::int64_t ns) { rx_ns_ = ns; }
  void on_frame(std::span<const double> values, std::optional<std::uint64_t> counter) override;
  // Sends the batch in progress when its oldest sample is older than max_latency.
  void tick(std::int64_t now_ns);
  void flush();
  // The device was reopened: the next frame's gap is measured from the
  // counter if there is one, else estimated from the host clock.
  void mark_reconnect() { reconnected_ = true; }
  // Host time until which flush() would wait, or -1 when nothing is pending.
  std::int64_t pending_deadline_ns() const;

  const GapStats& stats() const { return stats_; }

  // Checkpoints (serial_source_checkpoint, capture_state.cpp): the stream index, the batch
  // in progress, the last counter, the timestamp anchor and the gap record.
  // A restored assembler reports the samples the device sent while the
  // capture was down as a gap before its next frame (cause "resume"):
  // from the frame counter, else estimated from the host clock.
  void save(driftflow::StateWriter& out) const;
  void restore(driftflow::StateReader& in);

 private:
  void report_gap(std::uint64_t missing, bool estimated, const char* cause);
  std::int64_t timestamp_of(std::uint64_t index) const;
  const char* outage_cause() const;

  AssemblerConfig config_;
  BatchHandler& handler_;
  GapDetector detector_;
  std::vector<double> values_;
  std::uint64_t next_index_ = 0;
  std::uint64_t batch_first_index_ = 0;
  std::int64_t batch_first_ts_ = 0;
  std::int64_t batch_first_rx_ = 0;
  std::int64_t rx_ns_ = 0;
  std::int64_t last_frame_rx_ = 0;
  bool any_frame_ = false;
  bool reconnected_ = false;
  bool resumed_ = false;            // restored from a checkpoint, no frame since
  std::uint64_t anchor_index_ = 0;  // counter timestamps: index and time of the anchor frame
  std::int64_t anchor_ns_ = 0;
  GapStats stats_;
};

}  // namespace serial
