#pragma once
// What the text and binary framing parsers have in common: they are fed
// arbitrary chunks of a byte stream (a frame may be split across reads) and
// hand every intact frame to a FrameSink. They never allocate per frame.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace serial {

// Counters of one parser; every byte fed is either in a good frame, in a
// bad frame or line (bad_bytes), neutral (line ends, empty lines, header),
// or still pending (an incomplete frame at the end of the last chunk).
struct ParseStats {
  std::uint64_t bytes_fed = 0;
  std::uint64_t good_frames = 0;
  std::uint64_t bad_checksums = 0;    // binary: frames whose checksum failed
  std::uint64_t resyncs = 0;          // binary: times bytes were skipped to find a sync word
  std::uint64_t malformed_lines = 0;  // text: lines that did not parse
  std::uint64_t invalid_values = 0;   // binary: intact frames with a NaN/inf float field (dropped)
  std::uint64_t bad_bytes = 0;        // bytes not part of any good frame / line
  std::uint64_t truncated_bytes = 0;  // bytes of an incomplete frame at end of stream
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // One intact frame: the selected channel values (already scaled) and the
  // frame counter when the framing has one. `values` is only valid during the call.
  virtual void on_frame(std::span<const double> values, std::optional<std::uint64_t> counter) = 0;
};

class FrameParser {
 public:
  virtual ~FrameParser() = default;
  virtual void feed(std::span<const std::uint8_t> chunk, FrameSink& sink) = 0;
  // End of stream: counts what is left as truncated; parses a last complete
  // frame that was waiting for confirmation.
  virtual void finish(FrameSink& sink) = 0;
  // Forget partial input (after a reconnect the old bytes have no continuation).
  virtual void reset_partial() = 0;
  virtual std::size_t channels() const = 0;
  // Width in bits of the frame counter, 0 when the framing has none.
  virtual unsigned counter_bits() const = 0;
  virtual const ParseStats& stats() const = 0;
  // A capture resumed from a checkpoint goes on counting from its saved figures.
  virtual void restore_stats(const ParseStats& stats) = 0;
};

}  // namespace serial
