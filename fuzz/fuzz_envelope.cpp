// Fuzz target: the payload of a DATA message from the network. The receiver
// renumbers it (renumber_envelope) and forwards it; the node runner decodes
// it into an Envelope and hands the Batch / ModelUpdate to a plugin, which
// reads it with the batch_util helpers. Checked here:
//  - renumbering never reads or writes out of bounds, and it keeps what a
//    decodable envelope carries (same body; parseable stays parseable);
//  - what a plugin is given can be walked sample by sample within bounds.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <zmq.hpp>

#include "driftflow/batch_util.hpp"
#include "driftflow/messages.pb.h"
#include "runtime/envelope_codec.hpp"

namespace {

using driftflow::msg::Envelope;

// As a typical filter does: every sample, every channel.
double walk(const driftflow::msg::Batch& batch) {
  const auto v = driftflow::values(batch);
  const std::size_t n = driftflow::sample_count(batch);
  const std::size_t channels = batch.channels() == 0 ? 1 : batch.channels();
  if (n * channels > v.size()) std::abort();
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c) sum += v[i * channels + c];
  }
  return sum;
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
