#include "sink_state.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace allan {

void Stream::append(std::span<const double> values) {
  if (channels == 1) {
    series[0].insert(series[0].end(), values.begin(), values.end());
    return;
  }
  const std::size_t samples = values.size() / channels;
  for (unsigned c = 0; c < channels; ++c) {
    auto& s = series[c];
    for (std::size_t i = 0; i < samples; ++i) s.push_back(values[i * channels + c]);
  }
}

// Per input: whether it has started, then its label, unit, rate (its bits,
// so the curve's taus come out the same), channel count and each channel's
// samples (raw doubles: bit for bit).
void save_streams(const Streams& streams, driftflow::StateWriter& out) {
  for (const auto& stream : streams) {
    out.flag(stream.has_value());
    if (!stream) continue;
    out.text(stream->label);
    out.text(stream->unit);
    out.value(stream->rate);
    out.value<std::uint32_t>(stream->channels);
    for (const auto& series : stream->series) out.values(series);
  }
}

Streams restore_streams(driftflow::StateReader& in) {
  Streams streams;
  for (std::size_t port = 0; port < streams.size(); ++port) {
    if (!in.flag("an input's started flag")) continue;
    Stream& s = streams[port].emplace();
    s.label = in.text();
    s.unit = in.text();
    s.rate = in.value<double>();
    s.channels = in.value<std::uint32_t>();
    if (s.channels == 0) throw std::runtime_error("saved state has a stream without channels");
    // Each channel's run takes at least its 8-byte length: a count the
    // remaining bytes cannot hold is refused before reserve() allocates.
    if (s.channels > in.remaining() / sizeof(std::uint64_t)) {
      throw std::runtime_error("saved state: " + std::to_string(s.channels) +
                               " channels in stream '" + s.label + "', more than its " +
                               std::to_string(in.remaining()) + " remaining bytes can hold");
    }
    s.series.reserve(s.channels);
    for (unsigned c = 0; c < s.channels; ++c) {
      s.series.push_back(in.values<double>());
      // append() gives every channel one value per sample.
      if (s.series[c].size() != s.series[0].size()) {
        throw std::runtime_error("saved state has channels of different lengths in stream '" +
                                 s.label + "'");
      }
    }
  }
  if (in.remaining() != 0) {
    throw std::runtime_error("saved state has " + std::to_string(in.remaining()) +
                             " bytes more than allan_sink wrote");
  }
  return streams;
}

}  // namespace allan
