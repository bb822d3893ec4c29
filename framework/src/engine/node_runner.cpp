#include "engine/node_runner.hpp"

#include <charconv>
#include <chrono>

#include "driftflow/batch_util.hpp"
#include "runtime/envelope_codec.hpp"
#include "runtime/tsan_handoff.hpp"

namespace driftflow {
namespace {

// Thrown inside a node thread to unwind when another node has failed.
struct Aborted {};

constexpr auto kPollInterval = std::chrono::milliseconds(100);

// A batch holds whole samples of at least one channel; "" when it does,
// else "N values and C channels" for the error message.
std::string shape_problem(const msg::Batch& batch) {
  if (batch.channels() != 0 && batch.values_size() % static_cast<int>(batch.channels()) == 0) {
    return {};
  }
  return std::to_string(batch.values_size()) + " values and " + std::to_string(batch.channels()) +
         " channels";
}

// Shortest text that reads back as the same double.
std::string format_double(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

}  // namespace

NodeRunner::NodeRunner(const ResolvedNode& node, NodeInstance instance, RunShared& shared)
    : name_(node.name),
      role_(node.plugin->info().role),
      info_(&node.plugin->info()),
      instance_(std::move(instance)),
      shared_(shared) {}

NodeRunner::~NodeRunner() = default;

void NodeRunner::add_input(const std::string& port, const std::string& stream, MessageKind kind,
                           zmq::socket_t socket) {
  Input& input = inputs_.emplace_back();
  input.port = port;
  input.stream = stream;
  input.kind = kind;
  input.socket = std::move(socket);
}

void NodeRunner::declare_output(const std::string& port, const std::string& stream) {
  outputs_[port].stream = stream;
}

void NodeRunner::add_output_link(const std::string& port, const std::string& stream,
                                 zmq::socket_t socket) {
  auto& output = outputs_[port];
  output.stream = stream;
  output.links.push_back(std::move(socket));
}

bool NodeRunner::connected(const std::string& port) const {
  for (const auto& input : inputs_) {
    if (input.port == port) return true;
  }
  auto it = outputs_.find(port);
  return it != outputs_.end() && !it->second.links.empty();
}

const std::filesystem::path& NodeRunner::output_dir() {
  if (!output_dir_ready_) {
    output_dir_ = shared_.output_dir.empty() ? std::filesystem::path("out") : shared_.output_dir;
    std::filesystem::create_directories(output_dir_);
    output_dir_ready_ = true;
  }
  return output_dir_;
}

bool NodeRunner::stop_requested() const { return shared_.stopping(); }

void NodeRunner::log(const std::string& line) { shared_.log("[" + name_ + "] " + line); }

NodeRunner::Output* NodeRunner::output_for(const std::string& port, MessageKind kind) {
  for (const auto& spec : info_->ports) {
    if (spec.name == port && spec.direction == PortDirection::kOutput) {
      if (spec.kind != kind) {
        throw std::logic_error("emit on output '" + port + "' with a " + to_string(kind) +
                               ", port carries " + to_string(spec.kind));
      }
      auto it = outputs_.find(port);
      return it == outputs_.end() ? nullptr : &it->second;
    }
  }
  throw std::logic_error("emit on undeclared output port '" + port + "'");
}

void NodeRunner::send_envelope(Output& output, zmq::message_t& message) {
  ++output.sequence;
  handoff_release(message);
  for (std::size_t i = 0; i < output.links.size(); ++i) {
    zmq::message_t copy;
    const bool last = i + 1 == output.links.size();
    if (!last) copy.copy(message);  // shares the buffer (reference counted)
    zmq::message_t& to_send = last ? message : copy;
    // Blocking send with a timeout so a failed graph can still unwind.
    while (!output.links[i].send(to_send, zmq::send_flags::none)) {
      if (shared_.abort) throw Aborted{};
    }
  }
}

void NodeRunner::emit(const std::string& port, const msg::Batch& batch) {
  Output* output = output_for(port, MessageKind::kBatch);
  if (output == nullptr || output->links.empty()) return;
  if (auto problem = shape_problem(batch); !problem.empty()) {
    throw std::logic_error("emit on '" + port + "': batch of " + problem);
  }
  zmq::message_t message = encode_envelope(output->sequence, batch);
  output->samples += sample_count(batch);
  send_envelope(*output, message);
}

void NodeRunner::emit(const std::string& port, const msg::ModelUpdate& model) {
  Output* output = output_for(port, MessageKind::kModel);
  if (output == nullptr || output->links.empty()) return;
  zmq::message_t message = encode_envelope(output->sequence, model);
  send_envelope(*output, message);
}

void NodeRunner::send_end_of_stream() {
  for (auto& [port, output] : outputs_) {
    if (output.links.empty()) continue;
    msg::EndOfStream end;
    end.set_samples(output.samples);
    zmq::message_t message = encode_envelope(output.sequence, end);
    send_envelope(output, message);
  }
}

void NodeRunner::run() {
  try {
    if (inputs_.empty() && role_ == NodeRole::kSource) {
      run_source();
    } else {
      run_consumer();
    }
    send_end_of_stream();
  } catch (const Aborted&) {
    // Another node failed; its error is the one reported.
  } catch (const std::exception& e) {
    shared_.fail(name_, e.what());
  } catch (...) {
    shared_.fail(name_, "unknown exception");
  }
}

void NodeRunner::run_source() {
  Node& node = *instance_.node;
  while (!shared_.stopping()) {
    if (shared_.abort) throw Aborted{};
    if (!node.produce(*this)) break;
  }
  node.finish(*this);
}

void NodeRunner::run_consumer() {
  Node& node = *instance_.node;
  std::size_t open = inputs_.size();
  std::vector<zmq::pollitem_t> items;
  std::vector<Input*> polled;
  while (open > 0) {
    if (shared_.abort) throw Aborted{};
    items.clear();
    polled.clear();
    for (auto& input : inputs_) {
      if (input.ended) continue;
      items.push_back({input.socket.handle(), 0, ZMQ_POLLIN, 0});
      polled.push_back(&input);
    }
    zmq::poll(items.data(), items.size(), kPollInterval);
    for (std::size_t i = 0; i < items.size(); ++i) {
      if ((items[i].revents & ZMQ_POLLIN) == 0) continue;
      Input& input = *polled[i];
      zmq::message_t message;
      if (!input.socket.recv(message, zmq::recv_flags::dontwait)) continue;
      handoff_acquire(message);
      handle(input, message);
      if (input.ended) {
        --open;
        node.on_input_end(input.port, *this);
      }
    }
  }
  node.finish(*this);
}

void NodeRunner::check_stream_constants(Input& input, const msg::Batch& batch,
                                        const std::string& where) {
  if (!input.shaped) {
    input.shaped = true;
    input.channels = batch.channels();
    input.sample_rate_hz = batch.sample_rate_hz();
    input.unit = batch.unit();
    return;
  }
  std::string changed;
  if (batch.channels() != input.channels) {
    changed = "channels from " + std::to_string(input.channels) + " to " +
              std::to_string(batch.channels());
  } else if (batch.sample_rate_hz() != input.sample_rate_hz) {
    changed = "sample rate from " + format_double(input.sample_rate_hz) + " Hz to " +
              format_double(batch.sample_rate_hz()) + " Hz";
  } else if (batch.unit() != input.unit) {
    changed = "unit from '" + input.unit + "' to '" + batch.unit() + "'";
  }
  if (!changed.empty()) {
    throw std::runtime_error(where + ": the stream changed its " + changed + " at sample " +
                             std::to_string(batch.first_index()) +
                             " (channels, rate and unit are fixed for the whole stream)");
  }
}

void NodeRunner::handle(Input& input, const zmq::message_t& message) {
  const std::string where = "input '" + input.port + "' (stream '" + input.stream + "')";
  if (!decode_envelope(message, scratch_)) {
    throw std::runtime_error(where + ": undecodable message of " + std::to_string(message.size()) +
                             " bytes");
  }
  if (scratch_.sequence() != input.expected_sequence) {
    throw std::runtime_error(where + ": message gap: expected sequence " +
                             std::to_string(input.expected_sequence) + ", got " +
                             std::to_string(scratch_.sequence()));
  }
  ++input.expected_sequence;
  Node& node = *instance_.node;
  switch (scratch_.body_case()) {
    case msg::Envelope::kBatch: {
      if (input.kind != MessageKind::kBatch) throw std::runtime_error(where + ": unexpected Batch");
      // The same checks emit() makes: a batch from elsewhere (the network)
      // must not reach a node with a shape no node could have sent.
      const auto& batch = scratch_.batch();
      if (auto problem = shape_problem(batch); !problem.empty()) {
        throw std::runtime_error(where + ": malformed batch of " + problem);
      }
      check_stream_constants(input, batch, where);
      node.on_batch(input.port, batch, *this);
      break;
    }
    case msg::Envelope::kModel:
      if (input.kind != MessageKind::kModel) {
        throw std::runtime_error(where + ": unexpected ModelUpdate");
      }
      node.on_model(input.port, scratch_.model(), *this);
      break;
    case msg::Envelope::kEnd:
      input.ended = true;
      break;
    case msg::Envelope::BODY_NOT_SET:
      throw std::runtime_error(where + ": message without body");
  }
}

}  // namespace driftflow
