#include "engine/network_link.hpp"

#include <sstream>
#include <stdexcept>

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
  std::size_t bad = 0;
  if (float32_ && !fits_float32(batch->values(), bad)) {
    const std::size_t channels = batch->channels();
    std::ostringstream value;
    value.precision(17);
    value << batch->values()[bad];
    throw std::runtime_error(
        "stream '" + stream_ + "' is sent as float32 (network sample_format: FLOAT32), but " +
        "sample " + std::to_string(batch->first_index() + bad / channels) +
        (channels > 1 ? " channel " + std::to_string(bad % channels) : std::string()) + " is " +
        value.str() + ", which float32 cannot hold exactly; send it as FLOAT64, or send the " +
        "stream a float32 source produces");
  }
  zmq::message_t envelope = encode_envelope(sequence, *batch, float32_, buffers_.get());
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

void NetworkLink::push_checkpoint(std::uint64_t id) {
  zmq::message_t id_frame(&id, sizeof id), empty;
  while (!socket_.send(id_frame, zmq::send_flags::sndmore)) {
    if (shared_.abort) throw Aborted{};
  }
  while (!socket_.send(empty, zmq::send_flags::none)) {
    if (shared_.abort) throw Aborted{};
  }
}

}  // namespace driftflow
