#include "net/envelope_frames.hpp"

#include <google/protobuf/io/coded_stream.h>

namespace driftflow::net {

namespace io = google::protobuf::io;

std::size_t varint_size(std::size_t value) { return io::CodedOutputStream::VarintSize64(value); }

std::uint8_t* write_varint(std::size_t value, std::uint8_t* at) {
  return io::CodedOutputStream::WriteVarint64ToArray(value, at);
}

std::vector<std::span<const std::uint8_t>> split_envelopes(std::span<const std::uint8_t> payload,
                                                           std::uint32_t count) {
  std::vector<std::span<const std::uint8_t>> out;
  out.reserve(count);
  io::CodedInputStream in(payload.data(), static_cast<int>(payload.size()));
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint64_t length = 0;
    if (!in.ReadVarint64(&length)) return {};
    const auto at = static_cast<std::size_t>(in.CurrentPosition());
    if (length > payload.size() - at) return {};
    out.push_back(payload.subspan(at, static_cast<std::size_t>(length)));
    if (!in.Skip(static_cast<int>(length))) return {};
  }
  if (static_cast<std::size_t>(in.CurrentPosition()) != payload.size()) return {};
  return out;
}

}  // namespace driftflow::net
