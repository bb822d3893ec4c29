#pragma once
// The bytes of one message on a link: an msg::Envelope (messages.proto),
// written with its sequence number first so the number can be replaced
// without touching the body. Encoding, renumbering, decoding and a summary
// that reads the header fields without the sample values all live here, so
// there is one description of the layout, with the field numbers taken from
// the generated code.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <zmq.hpp>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"

namespace driftflow {

zmq::message_t encode_envelope(std::uint64_t sequence, const msg::Batch& batch);
// The same bytes as for the msg::Batch with these fields and values,
// written straight from the in-process batch (one copy of the values).
zmq::message_t encode_envelope(std::uint64_t sequence, const Batch& batch);
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::ModelUpdate& model);
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::EndOfStream& end);

// The same envelope with another sequence number (the body is copied as
// bytes, never parsed). Throws std::runtime_error on an undecodable number.
zmq::message_t renumber_envelope(const zmq::message_t& envelope, std::uint64_t sequence);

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

}  // namespace driftflow
