#pragma once
// Binary framing. A frame is laid out as
//
//   [sync word][counter (0/1/2/4 bytes)][field 0]...[field N-1][checksum (0/1/2/4 bytes)]
//
// with fields int16 / int32 / float32, all little- or all big-endian (the
// counter and the checksum use the same byte order). The checksum covers
// bytes [checksum_begin, checksum_end) of the frame; by default everything
// after the sync word up to the checksum.
//
// The parser hunts for the sync word, checks the whole frame, and hands the
// selected fields on, scaled. After garbage it resynchronizes by searching
// the next sync word. A frame whose checksum fails is dropped whole when a
// sync word follows it; otherwise its sync word is taken to be a false one
// (garbage that happened to match) and the search restarts one byte later.
// With checksum "none" a frame is only accepted when the next sync word
// follows it, so a truncated frame is never parsed as a sample (this costs
// one frame of latency).
#include <string>
#include <vector>

#include "checksum.hpp"
#include "frame_parser.hpp"

namespace serial {

enum class FieldType { kInt16, kInt32, kFloat32 };
std::size_t field_size(FieldType type);
// Parses "i16"/"int16", "i32"/"int32", "f32"/"float32".
std::optional<FieldType> parse_field_type(std::string_view name);

struct BinaryFramingConfig {
  std::vector<std::uint8_t> sync = {0xAA, 0x55};
  std::vector<FieldType> fields = {FieldType::kInt16, FieldType::kInt16, FieldType::kInt16};
  std::vector<std::size_t> columns;   // 0-based field indices to output; empty = all fields
  std::vector<double> scale = {1.0};  // one for all columns, or one per output column
  bool big_endian = false;
  std::size_t counter_bytes = 0;  // 0 (none), 1, 2 or 4
  ChecksumKind checksum = ChecksumKind::kNone;
  // Byte range of the frame covered by the checksum; negative = default
  // (begin: just after the sync word, end: just before the checksum).
  long checksum_begin = -1;
  long checksum_end = -1;
};

void validate(const BinaryFramingConfig& config);

class BinaryFramer final : public FrameParser {
 public:
  explicit BinaryFramer(BinaryFramingConfig config);

  void feed(std::span<const std::uint8_t> chunk, FrameSink& sink) override;
  void finish(FrameSink& sink) override;
  void reset_partial() override;
  std::size_t channels() const override { return columns_.size(); }
  unsigned counter_bits() const override {
    return static_cast<unsigned>(8 * config_.counter_bytes);
  }
  const ParseStats& stats() const override { return stats_; }
  void restore_stats(const ParseStats& stats) override { stats_ = stats; }
  std::size_t frame_size() const { return frame_size_; }

 private:
  // Parses as many frames from buffer_ as possible; `at_end` = no more input.
  void drain(FrameSink& sink, bool at_end);
  std::size_t find_sync(std::size_t from) const;
  bool sync_at(std::size_t pos) const;
  std::size_t sync_prefix_at_end() const;
  bool checksum_ok(const std::uint8_t* frame) const;
  void emit(const std::uint8_t* frame, FrameSink& sink);
  void discard(std::size_t count);

  BinaryFramingConfig config_;
  std::vector<std::size_t> columns_;
  std::vector<std::size_t> field_offsets_;  // offset of each field in the frame
  std::vector<double> scale_;               // one per output column
  std::size_t frame_size_ = 0;
  std::size_t counter_offset_ = 0;
  std::size_t checksum_offset_ = 0;
  std::size_t sum_begin_ = 0, sum_end_ = 0;
  std::vector<std::uint8_t> buffer_;  // unparsed bytes
  std::size_t head_ = 0;              // first unparsed byte in buffer_
  bool locked_ = true;                // false while bytes are being skipped (a resync is under way)
  std::vector<double> values_;
  ParseStats stats_;
};

}  // namespace serial
