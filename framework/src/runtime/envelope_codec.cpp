#include "runtime/envelope_codec.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/wire_format_lite.h>

#include <cstring>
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
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED): {
        std::uint32_t length = 0;
        if (!in.ReadVarint32(&length) || length % sizeof(double) != 0 || !in.Skip(length)) {
          return false;
        }
        values += length / sizeof(double);
        break;
      }
      case tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_FIXED64):
        if (!in.Skip(sizeof(double))) return false;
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
  using Out = io::CodedOutputStream;
  const auto values = batch.values();
  const std::size_t values_bytes = values.size_bytes();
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
  zmq::message_t message(size);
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
    at = Out::WriteVarint32ToArray(
        tag(msg::Batch::kValuesFieldNumber, Wire::WIRETYPE_LENGTH_DELIMITED), at);
    at = Out::WriteVarint64ToArray(values_bytes, at);
    // Little-endian doubles, as protobuf's packed fixed64 on this platform.
    std::memcpy(at, values.data(), values_bytes);
    at += values_bytes;
  }
  if (!batch.label().empty()) {
    at = Wire::WriteStringToArray(msg::Batch::kLabelFieldNumber, batch.label(), at);
  }
  return message;
}

zmq::message_t renumber_envelope(const zmq::message_t& envelope, std::uint64_t sequence) {
  const auto* data = static_cast<const std::uint8_t*>(envelope.data());
  const int size = static_cast<int>(envelope.size());
  io::CodedInputStream in(data, size);
  std::size_t skip = 0;
  // encode() writes the sequence first; proto3 omits a zero one when
  // another writer made the envelope, so its absence is accepted too.
  if (size > 0 && data[0] == kSequenceTag) {
    in.Skip(1);
    std::uint64_t old = 0;
    if (!in.ReadVarint64(&old)) throw std::runtime_error("undecodable envelope sequence");
    skip = static_cast<std::size_t>(in.CurrentPosition());
  }
  const std::size_t head = 1 + io::CodedOutputStream::VarintSize64(sequence);
  zmq::message_t out(head + envelope.size() - skip);
  auto* target = static_cast<std::uint8_t*>(out.data());
  target[0] = static_cast<std::uint8_t>(kSequenceTag);
  io::CodedOutputStream::WriteVarint64ToArray(sequence, target + 1);
  std::memcpy(target + head, data + skip, envelope.size() - skip);
  return out;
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
      if (!in.ReadVarint32(&length)) return std::nullopt;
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
      if (!ok || !in.ConsumedEntireMessage()) return std::nullopt;
      in.PopLimit(limit);
    } else if (!Wire::SkipField(&in, t)) {
      return std::nullopt;
    }
  }
  if (!in.ConsumedEntireMessage()) return std::nullopt;
  return out;
}

}  // namespace driftflow
