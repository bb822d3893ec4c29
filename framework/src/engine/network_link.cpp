#include "engine/network_link.hpp"

#include "engine/input_queues.hpp"
#include "runtime/envelope_codec.hpp"
#include "runtime/tsan_handoff.hpp"

namespace driftflow {

void NetworkLink::send(zmq::message_t& envelope) {
  handoff_release(envelope);
  // Blocking send with a timeout so a failed graph can still unwind.
  while (!socket_.send(envelope, zmq::send_flags::none)) {
    if (shared_.abort) throw Aborted{};
  }
}

void NetworkLink::push_batch(BatchPtr&& batch, std::uint64_t sequence) {
  zmq::message_t envelope = encode_envelope(sequence, *batch);
  batch.reset();  // back to its pool before the send may block
  send(envelope);
}

void NetworkLink::push_model(const ModelPtr& model, std::uint64_t sequence) {
  zmq::message_t envelope = encode_envelope(sequence, *model);
  send(envelope);
}

void NetworkLink::push_end(std::uint64_t samples, std::uint64_t sequence) {
  msg::EndOfStream end;
  end.set_samples(samples);
  zmq::message_t envelope = encode_envelope(sequence, end);
  send(envelope);
}

}  // namespace driftflow
