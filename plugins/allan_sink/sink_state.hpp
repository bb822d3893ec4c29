#pragma once
// What allan_sink holds between messages: every sample each input port has
// received, per channel, with the stream's label, unit and rate; and that
// record as checkpoint state (docs/checkpoint.md). The Allan deviation
// needs the whole record at the end, so a checkpoint saves all of it, every
// time: simple and exact, at the cost of writing the record again at each
// checkpoint (saving only what arrived since the previous one is a later
// improvement).
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "driftflow/state.hpp"

namespace allan {

// Everything one input port has received, one series per channel (the
// batches interleave them). Channels, rate and unit are those of the first
// batch: the engine keeps them fixed for the whole stream.
struct Stream {
  std::string label;
  std::string unit;
  double rate = 0.0;
  unsigned channels = 1;
  std::vector<std::vector<double>> series;  // by channel

  // Appends a batch's values, interleaved: values[i * channels + c].
  void append(std::span<const double> values);
};

// By input index (raw, filtered, in); empty until the port's first batch.
inline constexpr std::size_t kInputs = 3;
using Streams = std::array<std::optional<Stream>, kInputs>;

void save_streams(const Streams& streams, driftflow::StateWriter& out);
// Throws std::runtime_error when the bytes are not a state save_streams()
// wrote (short, inconsistent, or followed by more).
Streams restore_streams(driftflow::StateReader& in);

}  // namespace allan
