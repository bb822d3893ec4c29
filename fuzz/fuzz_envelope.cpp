// Fuzz target: the payload of a DATA message from the network. The receiver
// renumbers it (renumber_envelope) and forwards it; the node runner decodes
// it into an Envelope and hands the Batch / ModelUpdate to a plugin, which
// reads it from a pooled Batch. Checked here:
//  - renumbering never reads or writes out of bounds, and it keeps what a
//    decodable envelope carries (same body; parseable stays parseable);
//  - what a plugin is given can be walked sample by sample within bounds;
//  - the summary the network sender reads agrees with a full parse.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <zmq.hpp>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"
#include "runtime/envelope_codec.hpp"

namespace {

using driftflow::msg::Envelope;

// As the engine's network input does before a plugin sees it: refuse a
// shape no node could have sent, copy the values into a pooled batch, and
// walk it as a typical filter does: every sample, every channel.
double walk(const driftflow::msg::Batch& wire) {
  if (wire.channels() == 0 || wire.values_size() % static_cast<int>(wire.channels()) != 0) {
    return 0;
  }
  static driftflow::BatchPool pool;
  const std::size_t channels = wire.channels();
  const std::size_t n = static_cast<std::size_t>(wire.values_size()) / channels;
  driftflow::OutputBatch out = pool.allocate(n, wire.channels());
  std::copy(wire.values().begin(), wire.values().end(), out.values().begin());
  const driftflow::BatchPtr batch = out.release();
  const auto v = batch->values();
  if (batch->samples() != n || n * channels != v.size()) std::abort();
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c) sum += v[i * channels + c];
  }
  return sum;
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
  const bool shaped =
      !parsed.has_batch() ||
      (parsed.batch().channels() > 0 &&
       parsed.batch().values_size() % static_cast<int>(parsed.batch().channels()) == 0);
  if (!summary) {
    if (shaped) std::abort();  // only a batch of no whole samples may be refused
    return;
  }
  if (summary->sequence != parsed.sequence()) std::abort();
  if (static_cast<int>(summary->body) != static_cast<int>(parsed.body_case())) std::abort();
  if (parsed.has_batch()) {
    const auto& b = parsed.batch();
    if (summary->first_index != b.first_index()) std::abort();
    if (summary->samples * b.channels() != static_cast<std::uint64_t>(b.values_size())) {
      std::abort();
    }
  }
}

std::string without_sequence(Envelope e) {
  e.clear_sequence();
  return e.SerializeAsString();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Envelope scratch;  // reused, as NodeRunner does
  const zmq::message_t payload(data, size);
  const bool decodable = scratch.ParseFromArray(payload.data(), static_cast<int>(payload.size()));
  Envelope original;
  if (decodable) original = scratch;
  check_summary(payload, decodable, original);

  zmq::message_t local;
  try {
    local = driftflow::renumber_envelope(payload, 12345);
  } catch (const std::runtime_error&) {
    if (decodable) std::abort();  // a decodable envelope must renumber
    return 0;
  }
  const bool still = scratch.ParseFromArray(local.data(), static_cast<int>(local.size()));
  if (decodable && !still) std::abort();
  if (!still) return 0;
  if (decodable && without_sequence(scratch) != without_sequence(original)) std::abort();

  volatile double sink = 0;
  switch (scratch.body_case()) {
    case Envelope::kBatch:
      sink = walk(scratch.batch());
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
