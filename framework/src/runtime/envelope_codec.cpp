#include "runtime/envelope_codec.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/stubs/common.h>
#include <google/protobuf/wire_format_lite.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace driftflow {
namespace {

namespace io = google::protobuf::io;
using Wire = google::protobuf::internal::WireFormatLite;

constexpr std::uint32_t tag(int field_number, Wire::WireType type) {
  return Wire::MakeTag(field_number, type);
}
constexpr std::uint32_t kSequenceTag =
    tag(msg::Envelope::kSequenceFieldNumber, Wire::WIRETYPE_VARINT);

// Sequence first, then the body as one length-delimited field: the body is
// serialized straight into the ZeroMQ buffer, once, whatever the number of
// consumers.
template <class Body>
zmq::message_t encode(std::uint64_t sequence, int field_number, const Body& body) {
  const std::size_t body_size = body.ByteSizeLong();
  const std::uint32_t body_tag = tag(field_number, Wire::WIRETYPE_LENGTH_DELIMITED);
  const std::size_t size = io::CodedOutputStream::VarintSize32(kSequenceTag) +
                           io::CodedOutputStream::VarintSize64(sequence) +
                           io::CodedOutputStream::VarintSize32(body_tag) +
                           io::CodedOutputStream::VarintSize64(body_size) + body_size;
  zmq::message_t message(size);
  io::ArrayOutputStream array(message.data(), static_cast<int>(size));
  io::CodedOutputStream coded(&array);
  coded.WriteTag(kSequenceTag);
  coded.WriteVarint64(sequence);
  coded.WriteTag(body_tag);
  coded.WriteVarint64(body_size);
  body.SerializeWithCachedSizes(&coded);
  return message;
}

// Skips one packed run of values `width` bytes wide and counts them.
bool skip_packed(io::CodedInputStream& in, std::size_t width, std::uint64_t& values) {
  std::uint32_t length = 0;
  if (!in.ReadVarint32(&length) || length % width != 0 || !in.Skip(static_cast<int>(length))) {
    return false;
  }
  values += length / width;
  return true;
}

// Reads the Batch fields a transport needs; the values are skipped as one
// length-delimited run (packed) or counted one by one (unpacked writers).
bool summarize_batch(io::CodedInputStream& in, EnvelopeSummary& out) {
  std::uint64_t channels = 0;
  std::uint64_t values = 0;
  while (const std::uint32_t t = in.ReadTag()) {
    switch (t) {
      case tag(msg::Batch::kChannelsFieldNumber, Wire::WIRETYPE_VARINT):
        if (!in.ReadVarint64(&channels)) return false;
        break;
      case tag(msg::Batch::kSampleRateHzFieldNumber, Wire::WIRETYPE_FIXED64): {
        std::uint64_t bits = 0;
        if (!in.ReadLittleEndian64(&bits)) return false;
        std::memcpy(&out.sample_rate_hz, &bits, sizeof bits);
        break;
      }
      case tag(msg::Batch::kFirstIndexFieldNumber, Wire::WIRETYPE_VARINT):
        if (!in.ReadVarint64(&out.first_index)) return false;
        break;
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED):
        if (!skip_packed(in, sizeof(double), values)) return false;
        break;
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_FIXED64):
        if (!in.Skip(sizeof(double))) return false;
        ++values;
        break;
      case tag(msg::Batch::kValuesF32FieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED):
        if (!skip_packed(in, sizeof(float), values)) return false;
        break;
      case tag(msg::Batch::kValuesF32FieldNumber, Wire::WIRETYPE_FIXED32):
        if (!in.Skip(sizeof(float))) return false;
        ++values;
        break;
      default:
        if (!Wire::SkipField(&in, t)) return false;
    }
  }
  if (channels == 0 || values % channels != 0) return false;
  out.samples = values / channels;
  return true;
}

bool skip_fields(io::CodedInputStream& in) {
  while (const std::uint32_t t = in.ReadTag()) {
    if (!Wire::SkipField(&in, t)) return false;
  }
  return true;
}

bool summarize_model(io::CodedInputStream& in, EnvelopeSummary& out) {
  while (const std::uint32_t t = in.ReadTag()) {
    if (t == tag(msg::ModelUpdate::kWindowFirstIndexFieldNumber, Wire::WIRETYPE_VARINT)) {
      if (!in.ReadVarint64(&out.first_index)) return false;
    } else if (!Wire::SkipField(&in, t)) {
      return false;
    }
  }
  return true;
}

}  // namespace

zmq::message_t encode_envelope(std::uint64_t sequence, const msg::Batch& batch) {
  return encode(sequence, msg::Envelope::kBatchFieldNumber, batch);
}
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::ModelUpdate& model) {
  return encode(sequence, msg::Envelope::kModelFieldNumber, model);
}
zmq::message_t encode_envelope(std::uint64_t sequence, const msg::EndOfStream& end) {
  return encode(sequence, msg::Envelope::kEndFieldNumber, end);
}

// Writes a driftflow::Batch as msg::Batch bytes (messages.proto) without
// building the protobuf object: the same bytes protobuf would write (proto3
// omits fields at their default), with the values copied once, straight
// from the batch into the ZeroMQ buffer.
zmq::message_t encode_envelope(std::uint64_t sequence, const Batch& batch) {
  return encode_envelope(sequence, batch, false);
}

zmq::message_t encode_envelope(std::uint64_t sequence, const Batch& batch, bool float32,
                               WireBuffers* buffers) {
  using Out = io::CodedOutputStream;
  const auto values = batch.values();
  const std::size_t values_bytes = values.size() * (float32 ? sizeof(float) : sizeof(double));
  const int values_field =
      float32 ? msg::Batch::kValuesF32FieldNumber : msg::Batch::kValuesFieldNumber;
  const auto ts = static_cast<std::uint64_t>(batch.first_timestamp_ns());
  std::size_t body = 0;
  body += 1 + Out::VarintSize32(batch.channels());
  if (batch.sample_rate_hz() != 0) body += 1 + sizeof(double);
  if (batch.first_index() != 0) body += 1 + Out::VarintSize64(batch.first_index());
  if (ts != 0) body += 1 + Out::VarintSize64(ts);
  if (!batch.unit().empty())
    body += 1 + Out::VarintSize64(batch.unit().size()) + batch.unit().size();
  if (values_bytes != 0) body += 1 + Out::VarintSize64(values_bytes) + values_bytes;
  if (!batch.label().empty()) {
    body += 1 + Out::VarintSize64(batch.label().size()) + batch.label().size();
  }
  const std::uint32_t body_tag =
      tag(msg::Envelope::kBatchFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED);
  const std::size_t size = Out::VarintSize32(kSequenceTag) + Out::VarintSize64(sequence) +
                           Out::VarintSize32(body_tag) + Out::VarintSize64(body) + body;
  zmq::message_t message = buffers != nullptr ? buffers->message(size) : zmq::message_t(size);
  auto* at = static_cast<std::uint8_t*>(message.data());
  at = Out::WriteVarint32ToArray(kSequenceTag, at);
  at = Out::WriteVarint64ToArray(sequence, at);
  at = Out::WriteVarint32ToArray(body_tag, at);
  at = Out::WriteVarint64ToArray(body, at);
  at = Wire::WriteUInt32ToArray(msg::Batch::kChannelsFieldNumber, batch.channels(), at);
  if (batch.sample_rate_hz() != 0) {
    at = Wire::WriteDoubleToArray(msg::Batch::kSampleRateHzFieldNumber, batch.sample_rate_hz(), at);
  }
  if (batch.first_index() != 0) {
    at = Wire::WriteUInt64ToArray(msg::Batch::kFirstIndexFieldNumber, batch.first_index(), at);
  }
  if (ts != 0) {
    at = Wire::WriteInt64ToArray(msg::Batch::kFirstTimestampNsFieldNumber,
                                 batch.first_timestamp_ns(), at);
  }
  if (!batch.unit().empty()) {
    at = Wire::WriteStringToArray(msg::Batch::kUnitFieldNumber, batch.unit(), at);
  }
  if (values_bytes != 0) {
    at = Out::WriteVarint32ToArray(tag(values_field, Wire::WIRETYPE_LENGTH_DELIMITED), at);
    at = Out::WriteVarint64ToArray(values_bytes, at);
    // Little-endian, as protobuf's packed fixed64 / fixed32 on this platform.
    if (float32) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        const float f = static_cast<float>(values[i]);
        std::memcpy(at + i * sizeof f, &f, sizeof f);  // no alignment assumed
      }
    } else {
      std::memcpy(at, values.data(), values_bytes);
    }
    at += values_bytes;
  }
  if (!batch.label().empty()) {
    at = Wire::WriteStringToArray(msg::Batch::kLabelFieldNumber, batch.label(), at);
  }
  return message;
}

bool decode_envelope(const zmq::message_t& envelope, msg::Envelope& out) {
  return out.ParseFromArray(envelope.data(), static_cast<int>(envelope.size()));
}

std::optional<EnvelopeSummary> summarize_envelope(const zmq::message_t& envelope) {
  io::CodedInputStream in(static_cast<const std::uint8_t*>(envelope.data()),
                          static_cast<int>(envelope.size()));
  EnvelopeSummary out;
  while (const std::uint32_t t = in.ReadTag()) {
    const int field = static_cast<int>(Wire::GetTagFieldNumber(t));
    const bool delimited = Wire::GetTagWireType(t) == Wire::WIRETYPE_LENGTH_DELIMITED;
    if (t == kSequenceTag) {
      if (!in.ReadVarint64(&out.sequence)) return std::nullopt;
    } else if (delimited && (field == msg::Envelope::kBatchFieldNumber ||
                             field == msg::Envelope::kModelFieldNumber ||
                             field == msg::Envelope::kEndFieldNumber)) {
      std::uint32_t length = 0;
      // A body longer than what is left is cut short, not a message (the
      // stream would read the end of the buffer as the end of the body).
      if (!in.ReadVarint32(&length) ||
          length > envelope.size() - static_cast<std::size_t>(in.CurrentPosition())) {
        return std::nullopt;
      }
      const auto limit = in.PushLimit(static_cast<int>(length));
      out.body = static_cast<msg::Envelope::BodyCase>(field);
      bool ok = true;
      if (field == msg::Envelope::kBatchFieldNumber) {
        ok = summarize_batch(in, out);
      } else if (field == msg::Envelope::kModelFieldNumber) {
        ok = summarize_model(in, out);
      } else {
        ok = skip_fields(in);
      }
      // ReadTag() also ends on a malformed tag: only the limit is an end.
      if (!ok || !in.ConsumedEntireMessage() || in.BytesUntilLimit() != 0) return std::nullopt;
      in.PopLimit(limit);
    } else if (!Wire::SkipField(&in, t)) {
      return std::nullopt;
    }
  }
  if (!in.ConsumedEntireMessage() ||
      static_cast<std::size_t>(in.CurrentPosition()) != envelope.size()) {
    return std::nullopt;
  }
  return out;
}

namespace {

// The view takes only what encoders write and leaves anything else (other
// fields, a tag written in more bytes than protobuf's parser accepts) to
// protobuf, so the two never disagree on what a message says.
std::uint32_t read_tag(io::CodedInputStream& in) {
  const int before = in.CurrentPosition();
  const std::uint32_t t = in.ReadTag();
  return in.CurrentPosition() - before > 2 ? 0 : t;  // our tags take one or two bytes
}

// Reads the Batch fields and the places of its values, as summarize_batch
// reads them, without copying anything.
bool view_batch(io::CodedInputStream& in, const std::uint8_t* base, BatchView& out) {
  bool float64 = false;
  auto add_run = [&](bool is_float32, std::size_t count, std::size_t width) {
    const auto at = static_cast<std::size_t>(in.CurrentPosition());
    if (!in.Skip(static_cast<int>(count * width))) return false;
    (is_float32 ? out.float32 : float64) = true;
    if (out.float32 && float64) return false;  // one format per batch
    out.runs.push_back({base + at, count});
    out.values += count;
    return true;
  };
  while (const std::uint32_t t = read_tag(in)) {
    switch (t) {
      case tag(msg::Batch::kChannelsFieldNumber, Wire::WIRETYPE_VARINT): {
        std::uint64_t channels = 0;
        if (!in.ReadVarint64(&channels) || channels > UINT32_MAX) return false;
        out.channels = static_cast<std::uint32_t>(channels);
        break;
      }
      case tag(msg::Batch::kSampleRateHzFieldNumber, Wire::WIRETYPE_FIXED64): {
        std::uint64_t bits = 0;
        if (!in.ReadLittleEndian64(&bits)) return false;
        out.sample_rate_hz = std::bit_cast<double>(bits);
        break;
      }
      case tag(msg::Batch::kFirstIndexFieldNumber, Wire::WIRETYPE_VARINT):
        if (!in.ReadVarint64(&out.first_index)) return false;
        break;
      case tag(msg::Batch::kFirstTimestampNsFieldNumber, Wire::WIRETYPE_VARINT): {
        std::uint64_t bits = 0;
        if (!in.ReadVarint64(&bits)) return false;
        out.first_timestamp_ns = static_cast<std::int64_t>(bits);
        break;
      }
      case tag(msg::Batch::kUnitFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED):
      case tag(msg::Batch::kLabelFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED): {
        std::uint32_t length = 0;
        if (!in.ReadVarint32(&length)) return false;
        const auto at = static_cast<std::size_t>(in.CurrentPosition());
        if (!in.Skip(static_cast<int>(length))) return false;
        const std::string_view text(reinterpret_cast<const char*>(base + at), length);
        // As protobuf's parser does for a proto3 string.
        if (!google::protobuf::internal::IsStructurallyValidUTF8(text.data(),
                                                                 static_cast<int>(length))) {
          return false;
        }
        (Wire::GetTagFieldNumber(t) == msg::Batch::kUnitFieldNumber ? out.unit : out.label) = text;
        break;
      }
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED):
      case tag(msg::Batch::kValuesF32FieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED): {
        const bool f32 = Wire::GetTagFieldNumber(t) == msg::Batch::kValuesF32FieldNumber;
        const std::size_t width = f32 ? sizeof(float) : sizeof(double);
        std::uint32_t length = 0;
        if (!in.ReadVarint32(&length) || length % width != 0) return false;
        if (!add_run(f32, length / width, width)) return false;
        break;
      }
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_FIXED64):
        if (!add_run(false, 1, sizeof(double))) return false;
        break;
      case tag(msg::Batch::kValuesF32FieldNumber, Wire::WIRETYPE_FIXED32):
        if (!add_run(true, 1, sizeof(float))) return false;
        break;
      default:
        return false;  // not written by encoders: protobuf decides
    }
  }
  return out.channels != 0 && out.values % out.channels == 0;
}

}  // namespace

void BatchView::copy_values(double* out) const {
  for (const Run& run : runs) {
    if (run.count == 0) continue;  // an empty packed field: `out` may be null
    if (float32) {
      for (std::size_t i = 0; i < run.count; ++i) {
        float f = 0;
        std::memcpy(&f, run.bytes + i * sizeof f, sizeof f);
        out[i] = f;
      }
    } else {
      std::memcpy(out, run.bytes, run.count * sizeof(double));
    }
    out += run.count;
  }
}

std::optional<BatchView> view_batch_envelope(const zmq::message_t& envelope) {
  const auto* base = static_cast<const std::uint8_t*>(envelope.data());
  io::CodedInputStream in(base, static_cast<int>(envelope.size()));
  BatchView out;
  bool body = false;
  while (const std::uint32_t t = read_tag(in)) {
    if (t == kSequenceTag) {
      if (!in.ReadVarint64(&out.sequence)) return std::nullopt;
      continue;
    }
    // One batch body, as encoders write it; anything else (another body, a
    // repeated one that protobuf would merge): protobuf decides.
    if (body || t != tag(msg::Envelope::kBatchFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED)) {
      return std::nullopt;
    }
    body = true;
    std::uint32_t length = 0;
    // A body longer than what is left is cut short, not a message (the
    // stream would read the end of the buffer as the end of the body).
    if (!in.ReadVarint32(&length) ||
        length > envelope.size() - static_cast<std::size_t>(in.CurrentPosition())) {
      return std::nullopt;
    }
    const auto limit = in.PushLimit(static_cast<int>(length));
    // ReadTag() also ends on a malformed tag: only the limit is an end.
    if (!view_batch(in, base, out) || !in.ConsumedEntireMessage() || in.BytesUntilLimit() != 0) {
      return std::nullopt;
    }
    in.PopLimit(limit);
  }
  if (!body || !in.ConsumedEntireMessage() ||
      static_cast<std::size_t>(in.CurrentPosition()) != envelope.size()) {
    return std::nullopt;
  }
  return out;
}

namespace {

// NaN and the infinities are float32 values; a finite double beyond
// float32's range is not (and converting it would be undefined).
bool fits(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  const bool in_range = std::fabs(v) <= kMax;
  const double clamped = in_range ? v : 0.0;
  return (in_range & (static_cast<double>(static_cast<float>(clamped)) == v)) |
         !(std::fabs(v) < std::numeric_limits<double>::infinity());
}

}  // namespace

bool fits_float32(std::span<const double> values, std::size_t& first_bad) {
  // Branch-free over the whole span (vectorized); the index only on failure.
  bool all = true;
  for (const double v : values) all &= fits(v);
  if (all) return true;
  first_bad = static_cast<std::size_t>(std::find_if_not(values.begin(), values.end(), fits) -
                                       values.begin());
  return false;
}

}  // namespace driftflow
