#pragma once
// The payload of a DATA message that carries several envelopes (protocol
// 1.2, WireHeader.messages > 1): each envelope as a varint length and its
// bytes, back to back. Lengths are protobuf varints (the same encoding as
// the envelopes themselves).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace driftflow::net {

std::size_t varint_size(std::size_t value);
// Writes `value` at `at`; returns the byte after it.
std::uint8_t* write_varint(std::size_t value, std::uint8_t* at);

// The `count` envelopes of `payload`, or an empty vector when the payload
// is not exactly that many (a length past the end, bytes left over).
std::vector<std::span<const std::uint8_t>> split_envelopes(std::span<const std::uint8_t> payload,
                                                           std::uint32_t count);

}  // namespace driftflow::net
