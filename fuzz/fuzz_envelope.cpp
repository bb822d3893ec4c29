// Fuzz target: the payload of a DATA message from the network. The receiver
// forwards it as it arrived; the engine's network input reads a batch in
// place (view_batch_envelope) and copies its values into a pooled Batch, and
// parses anything else with protobuf. Checked here:
//  - the view never reads out of bounds, and where it takes a batch it
//    agrees with a full protobuf parse, field by field and value by value;
//  - what a plugin is given can be walked sample by sample within bounds;
//  - the summary the network sender reads agrees with a full parse.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"
#include "runtime/envelope_codec.hpp"

namespace {

using driftflow::msg::Envelope;

// As the engine's network input does before a plugin sees it: copy the
// values into a pooled batch, and walk it as a typical filter does: every
// sample, every channel.
double walk(const driftflow::BatchView& wire) {
  static driftflow::BatchPool pool;
  const std::size_t channels = wire.channels;
  const std::size_t n = wire.samples();
  driftflow::OutputBatch out = pool.allocate(n, wire.channels);
  wire.copy_values(out.values().data());
  const driftflow::BatchPtr batch = out.release();
  const auto v = batch->values();
  if (batch->samples() != n || n * channels != v.size()) std::abort();
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c) sum += v[i * channels + c];
  }
  return sum;
}

bool same_value(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (a != a && b != b);
}

// What the view takes, protobuf parses to the same fields and values.
void check_view(const driftflow::BatchView& w, bool decodable, const Envelope& parsed) {
  if (!decodable || parsed.body_case() != Envelope::kBatch) std::abort();
  const auto& b = parsed.batch();
  if (w.sequence != parsed.sequence() || w.channels != b.channels() ||
      w.first_index != b.first_index() || w.first_timestamp_ns != b.first_timestamp_ns() ||
      w.unit != b.unit() || w.label != b.label() ||
      !same_value(w.sample_rate_hz, b.sample_rate_hz())) {
    std::abort();
  }
  if (b.values_size() > 0 && b.values_f32_size() > 0) std::abort();  // the view refuses a mix
  std::vector<double> values(w.values);
  w.copy_values(values.data());
  const std::size_t expected = static_cast<std::size_t>(b.values_size() + b.values_f32_size());
  if (values.size() != expected) std::abort();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double want = w.float32 ? static_cast<double>(b.values_f32(static_cast<int>(i)))
                                  : b.values(static_cast<int>(i));
    if (!same_value(values[i], want)) std::abort();
  }
}

// The summary a network sender keeps of an envelope: any bytes are read
// within bounds, and on an envelope as encoders write it (canonical bytes)
// it agrees with a full parse.
void check_summary(const zmq::message_t& payload, bool decodable, const Envelope& parsed) {
  (void)driftflow::summarize_envelope(payload);
  if (!decodable) return;
  const std::string canonical = parsed.SerializeAsString();
  const auto summary =
      driftflow::summarize_envelope(zmq::message_t(canonical.data(), canonical.size()));
  const auto values = [](const driftflow::msg::Batch& b) {
    return static_cast<std::uint64_t>(b.values_size()) +
           static_cast<std::uint64_t>(b.values_f32_size());
  };
  const bool shaped =
      !parsed.has_batch() ||
      (parsed.batch().channels() > 0 && values(parsed.batch()) % parsed.batch().channels() == 0);
  if (!summary) {
    if (shaped) std::abort();  // only a batch of no whole samples may be refused
    return;
  }
  if (summary->sequence != parsed.sequence()) std::abort();
  if (static_cast<int>(summary->body) != static_cast<int>(parsed.body_case())) std::abort();
  if (parsed.has_batch()) {
    const auto& b = parsed.batch();
    if (summary->first_index != b.first_index()) std::abort();
    if (summary->samples * b.channels() != values(b)) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Envelope scratch;  // reused, as NodeRunner does
  const zmq::message_t payload(data, size);
  const bool decodable = scratch.ParseFromArray(payload.data(), static_cast<int>(payload.size()));
  Envelope original;
  if (decodable) original = scratch;
  check_summary(payload, decodable, original);

  if (const auto view = driftflow::view_batch_envelope(payload)) {
    check_view(*view, decodable, original);
    volatile double sum = walk(*view);
    (void)sum;
    return 0;
  }
  if (!decodable) return 0;
  scratch = original;
  volatile double sink = 0;
  switch (scratch.body_case()) {
    case Envelope::kBatch:  // the network input refuses what the view did not take
      break;
    case Envelope::kModel:
      for (double a : scratch.model().ar()) sink = sink + a;
      for (double m : scratch.model().ma()) sink = sink + m;
      break;
    case Envelope::kEnd:
      sink = static_cast<double>(scratch.end().samples());
      break;
    case Envelope::BODY_NOT_SET:
      break;
  }
  (void)sink;
  return 0;
}
