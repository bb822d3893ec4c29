#pragma once
// The bytes of one message on a link: an msg::Envelope (messages.proto),
// written with its sequence number first so the number can be replaced
// without touching the body. Encoding, decoding, an in-place view of a
// batch and a summary that reads the header fields without the sample
// values all live here, so
// there is one description of the layout, with the field numbers taken from
// the generated code.
#include <boost/container/small_vector.hpp>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <zmq.hpp>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"
#include "runtime/wire_buffers.hpp"

namespace driftflow {

zmq::message_t encode_envelope(std::uint64_t sequence, const msg::Batch& batch);
// The same bytes as for the msg::Batch with these fields and values,
// written straight from the in-process batch (one copy of the values).
zmq::message_t encode_envelope(std::uint64_t sequence, const Batch& batch);
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::ModelUpdate& model);
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::EndOfStream& end);

// As above with the values written as float32 (Batch.values_f32) when
// `float32` (the caller has checked that each value is exactly a float32),
// into a buffer from `buffers` when given.
zmq::message_t encode_envelope(std::uint64_t sequence, const Batch& batch, bool float32,
                               WireBuffers* buffers = nullptr);

// Parses into `out` (reused by the caller so decoding allocates nothing in
// steady state); false when the bytes are not an Envelope.
bool decode_envelope(const zmq::message_t& envelope, msg::Envelope& out);

// What a transport needs to know of an envelope to keep it in a replay
// buffer: read from the header fields, skipping the sample values.
struct EnvelopeSummary {
  std::uint64_t sequence = 0;
  msg::Envelope::BodyCase body = msg::Envelope::BODY_NOT_SET;
  std::uint64_t first_index = 0;  // Batch: first_index; ModelUpdate: window_first_index
  std::uint64_t samples = 0;      // Batch: values / channels
  double sample_rate_hz = 0;      // Batch only
};
std::optional<EnvelopeSummary> summarize_envelope(const zmq::message_t& envelope);

// A Batch envelope read in place: its fields, and where its values are, so
// a receiver fills a pooled batch with one copy of the values and nothing
// else (no protobuf object in between). Values may come in several runs
// (packed or not, as protobuf allows), float64 or float32, never both.
struct BatchView {
  struct Run {
    const std::uint8_t* bytes = nullptr;
    std::size_t count = 0;  // values in this run
  };
  std::uint64_t sequence = 0;
  std::uint32_t channels = 0;
  double sample_rate_hz = 0;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
  std::string_view unit;
  std::string_view label;
  bool float32 = false;
  std::size_t values = 0;  // over all runs
  boost::container::small_vector<Run, 2> runs;

  std::size_t samples() const { return channels == 0 ? 0 : values / channels; }
  // Writes the values, widened to double when float32; `out` holds `values`.
  void copy_values(double* out) const;
};
// The view of an envelope that is a Batch in the form encoders write
// (sequence, one batch body, only Batch fields, whole samples); nullopt for
// anything else (another body, other fields, channels 0, values not a
// multiple of channels, float64 and float32 values mixed, bytes that are
// not an Envelope), which the caller hands to protobuf to decide.
std::optional<BatchView> view_batch_envelope(const zmq::message_t& envelope);

// True when every value is exactly a float32 (NaN and infinities included),
// else false and `first_bad` is the index of the first that is not.
bool fits_float32(std::span<const double> values, std::size_t& first_bad);

}  // namespace driftflow
