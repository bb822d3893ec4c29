#include "engine/node_runner.hpp"

#include <cmath>

#include "driftflow/text.hpp"
#include "engine/finite_scan.hpp"

namespace driftflow {

NodeRunner::NodeRunner(const ResolvedNode& node, NodeInstance instance, RunShared& shared)
    : name_(node.name), instance_(std::move(instance)), shared_(shared) {
  for (const auto& spec : node.plugin->info().ports) {
    if (spec.direction == PortDirection::kInput) {
      if (inputs_.size() <= spec.index) inputs_.resize(spec.index + 1);
      inputs_[spec.index].name = spec.name;
      inputs_[spec.index].kind = spec.kind;
      inputs_[spec.index].accepts_units = spec.accepts_units;
      if (const PortSpec* other =
              find_port(node.plugin->info(), spec.same_unit_as, PortDirection::kInput)) {
        inputs_[spec.index].same_unit_as = other->index;
      }
      if (const auto target = node.params.find(spec.converts_to);
          !spec.converts_to.empty() && target != node.params.end()) {
        inputs_[spec.index].converts_to = target->second;
      }
    } else {
      if (outputs_.size() <= spec.index) outputs_.resize(spec.index + 1);
      outputs_[spec.index].name = spec.name;
      outputs_[spec.index].kind = spec.kind;
      outputs_[spec.index].may_emit_non_finite = spec.may_emit_non_finite;
    }
  }
}

NodeRunner::~NodeRunner() = default;

std::size_t NodeRunner::connected_inputs() const {
  std::size_t n = 0;
  for (const auto& input : inputs_) n += input.connected ? 1 : 0;
  return n;
}

void NodeRunner::add_input(PortIndex port, const std::string& name, const ResolvedStream& stream) {
  auto& in = inputs_.at(port);
  in.stream = name;
  in.kind = stream.kind;
  in.expected_unit = stream.unit;
  in.unit_hint = stream.unit_hint;
  in.connected = true;
  ++open_inputs_;
}

void NodeRunner::declare_output(PortIndex port, const std::string& stream) {
  outputs_.at(port).stream = stream;
}

void NodeRunner::add_link(PortIndex port, const std::string& stream, std::unique_ptr<Link> link) {
  auto& out = outputs_.at(port);
  out.stream = stream;
  out.links.push_back(std::move(link));
}

InputQueues& NodeRunner::make_queues(std::size_t capacity_bytes) {
  queues_ = std::make_unique<InputQueues>(inputs_.size(), capacity_bytes, shared_);
  return *queues_;
}

void NodeRunner::run_source() {
  try {
    Node& node = *instance_.node;
    bool more = true;
    while (more && !shared_.stopping()) {
      if (shared_.abort) throw Aborted{};
      guarded([&] { more = node.produce(*this); });
      if (more) inject_due_checkpoint();
    }
    finished_for_checkpoints();
    guarded([&] { node.finish(*this); });
    end_outputs();
  } catch (const Aborted&) {
    // Another node failed; its error is the one reported.
  } catch (const NodeFailure& failure) {
    shared_.fail(failure.node, failure.what);
  }
}

void NodeRunner::run_queued() {
  try {
    while (open_inputs_ > 0) {
      QueuedMessage message = queues_->pop();
      switch (message.kind) {
        case QueuedMessage::Kind::kBatch:
          deliver_batch(message.port, std::move(message.batch), message.sequence);
          break;
        case QueuedMessage::Kind::kModel:
          deliver_model(message.port, message.model, message.sequence);
          break;
        case QueuedMessage::Kind::kEnd:
          deliver_end(message.port, message.sequence);
          break;
        case QueuedMessage::Kind::kCheckpoint:
          deliver_checkpoint(message.port, message.checkpoint);
          break;
      }
    }
  } catch (const Aborted&) {
  } catch (const NodeFailure& failure) {
    shared_.fail(failure.node, failure.what);
  }
}

NodeRunner::InputState& NodeRunner::input(PortIndex port, const char* what) {
  if (port >= inputs_.size() || !inputs_[port].connected) {
    throw NodeFailure{name_, std::string(what) + " on unconnected input " + std::to_string(port)};
  }
  return inputs_[port];
}

std::string NodeRunner::where(const InputState& in) const {
  return "input '" + in.name + "' (stream '" + in.stream + "')";
}

void NodeRunner::check_sequence(InputState& in, std::uint64_t sequence) {
  if (sequence != in.expected_sequence) {
    throw NodeFailure{name_, where(in) + ": message gap: expected sequence " +
                                 std::to_string(in.expected_sequence) + ", got " +
                                 std::to_string(sequence)};
  }
  ++in.expected_sequence;
}

void NodeRunner::check_stream_constants(InputState& in, const Batch& batch) {
  if (!in.shaped) {
    in.shaped = true;
    in.channels = batch.channels();
    in.sample_rate_hz = batch.sample_rate_hz();
    in.unit = batch.unit();
    check_unit(in);
    return;
  }
  std::string changed;
  if (batch.channels() != in.channels) {
    changed =
        "channels from " + std::to_string(in.channels) + " to " + std::to_string(batch.channels());
  } else if (batch.sample_rate_hz() != in.sample_rate_hz) {
    changed = "sample rate from " + shortest_text(in.sample_rate_hz) + " Hz to " +
              shortest_text(batch.sample_rate_hz()) + " Hz";
  } else if (batch.unit() != in.unit) {
    changed = "unit from '" + in.unit + "' to '" + batch.unit() + "'";
  }
  if (!changed.empty()) {
    throw NodeFailure{name_, where(in) + ": the stream changed its " + changed + " at sample " +
                                 std::to_string(batch.first_index()) +
                                 " (channels, rate and unit are fixed for the whole stream)"};
  }
}

void NodeRunner::check_unit(const InputState& in) const {
  const std::string hint = in.unit_hint.empty() ? "" : "; " + in.unit_hint;
  const auto carried = [](const std::string& unit) {
    return unit.empty() ? std::string("no unit") : "'" + unit + "'";
  };
  if (in.expected_unit) {
    if (same_units(in.unit, *in.expected_unit)) return;
    throw NodeFailure{name_, where(in) + ": the stream carries " + carried(in.unit) +
                                 " but the graph says it carries " + carried(*in.expected_unit) +
                                 hint};
  }
  if (const auto refused = unit_not_accepted(in.unit, in.accepts_units)) {
    throw NodeFailure{name_, where(in) + " expects " + describe_unit_classes(in.accepts_units) +
                                 " but the stream carries " + carried(*refused) + hint};
  }
  // What validation could not see when a stream's unit was unknown until
  // now (a received stream whose binding states none): inputs that must
  // share a unit, and a conversion the node was asked for.
  const auto index = static_cast<PortIndex>(&in - inputs_.data());
  for (const auto& other : inputs_) {
    const auto other_index = static_cast<PortIndex>(&other - inputs_.data());
    if (!other.connected || other_index == index) continue;
    if (in.same_unit_as != other_index && other.same_unit_as != index) continue;
    const std::optional<std::string> known = other.shaped ? other.unit : other.expected_unit;
    if (known && !same_units(in.unit, *known)) {
      throw NodeFailure{name_, where(in) + " carries " + carried(in.unit) + " but " + where(other) +
                                   " carries " + carried(*known) + ": they must carry one unit"};
    }
  }
  if (!in.converts_to.empty()) {
    auto units = split_units(in.unit);
    if (units.empty()) units.emplace_back();
    for (const auto& unit : units) {
      if (!unit_conversion(unit, in.converts_to)) {
        throw NodeFailure{name_, where(in) + " carries " + carried(unit) +
                                     ", which does not convert to '" + in.converts_to + "'"};
      }
    }
  }
}

void NodeRunner::deliver_batch(PortIndex port, BatchPtr&& batch, std::uint64_t sequence) {
  InputState& in = input(port, "batch");
  check_sequence(in, sequence);
  if (in.kind != MessageKind::kBatch) throw NodeFailure{name_, where(in) + ": unexpected Batch"};
  check_stream_constants(in, *batch);
  current_ = std::move(batch);
  // Let go of the batch however the call ends: a node that throws must not
  // keep its producer's buffer past the run.
  struct Release {
    BatchPtr& held;
    ~Release() { held.reset(); }
  } release{current_};
  const Batch& view = *current_;
  guarded([&] { instance_.node->on_batch(port, view, *this); });
}

void NodeRunner::deliver_model(PortIndex port, const ModelPtr& model, std::uint64_t sequence) {
  InputState& in = input(port, "model");
  check_sequence(in, sequence);
  if (in.kind != MessageKind::kModel) {
    throw NodeFailure{name_, where(in) + ": unexpected ModelUpdate"};
  }
  guarded([&] { instance_.node->on_model(port, *model, *this); });
}

void NodeRunner::deliver_end(PortIndex port, std::uint64_t sequence) {
  InputState& in = input(port, "end of stream");
  check_sequence(in, sequence);
  input_ended(in, port);
}

void NodeRunner::input_ended(InputState& in, PortIndex port) {
  if (in.ended) return;
  in.ended = true;
  --open_inputs_;
  Node& node = *instance_.node;
  guarded([&] { node.on_input_end(port, *this); });
  // An input that ended counts as aligned: the marker being aligned (which
  // can no longer be committed) must not hold the others.
  if (checkpoint_aligning_ != 0) take_checkpoint_when_aligned();
  if (open_inputs_ == 0) {
    finished_for_checkpoints();
    guarded([&] { node.finish(*this); });
    end_outputs();
  }
}

NodeRunner::OutputState& NodeRunner::output(PortIndex port, MessageKind kind) {
  if (port >= outputs_.size()) {
    throw std::logic_error("emit on undeclared output port " + std::to_string(port));
  }
  auto& out = outputs_[port];
  if (out.kind != kind) {
    throw std::logic_error("emit on output '" + out.name + "' with a " + to_string(kind) +
                           ", port carries " + to_string(out.kind));
  }
  return out;
}

OutputBatch NodeRunner::allocate(const Output<Samples>& port, std::size_t samples,
                                 std::uint32_t channels) {
  return output(port.index, MessageKind::kBatch).pool->allocate(samples, channels);
}

OutputBatch NodeRunner::modify(const Output<Samples>& port, const Batch& in) {
  auto& out = output(port.index, MessageKind::kBatch);
  // In place when the batch being delivered is `in` and nobody else holds
  // it: the common case of a fused chain of filters.
  if (current_.get() == &in && in.use_count() == 1) return OutputBatch::reuse(std::move(current_));
  return out.pool->copy_of(in);
}

OutputBatch NodeRunner::allocate_like(const Output<Samples>& port, const Batch& in) {
  return output(port.index, MessageKind::kBatch).pool->shaped_like(in);
}

void NodeRunner::send(OutputState& out, BatchPtr&& batch) {
  const std::uint64_t sequence = out.sequence++;
  out.samples += batch->samples();
  push_to_all(out.links, std::move(batch), sequence);
}

void NodeRunner::emit(const Output<Samples>& port, OutputBatch batch) {
  auto& out = output(port.index, MessageKind::kBatch);
  if (!batch) throw std::logic_error("emit on '" + out.name + "' of an empty OutputBatch");
  if (out.links.empty()) return;
  if (!out.may_emit_non_finite && !all_finite(batch.values())) refuse_non_finite(out, batch);
  send(out, batch.release());
}

void NodeRunner::refuse_non_finite(const OutputState& out, const OutputBatch& batch) const {
  const std::span<const double> values = batch.values();
  const std::size_t at = first_non_finite(values);
  const double v = values[at];
  const std::size_t channels = batch.channels();
  throw std::runtime_error(
      "output '" + out.name + "' emitted " +
      (std::isnan(v) ? "NaN"
       : v > 0       ? "+inf"
                     : "-inf") +
      " at sample " + std::to_string(batch.first_index() + at / channels) +
      (channels > 1 ? " channel " + std::to_string(at % channels + 1) : std::string()) +
      ", but every stream is finite where it enters the graph: this node's arithmetic "
      "overflowed or divided zero by zero (check its parameters against the data's scale)");
}

void NodeRunner::forward(const Output<Samples>& port, const Batch& batch) {
  auto& out = output(port.index, MessageKind::kBatch);
  if (out.links.empty()) return;
  // A new reference, never the delivered one: the node may still read the
  // batch, or forward it again, after this call, so no consumer may take
  // it over to write in place.
  send(out, BatchPtr(&batch));
}

void NodeRunner::emit(const Output<Model>& port, const msg::ModelUpdate& model) {
  auto& out = output(port.index, MessageKind::kModel);
  if (out.links.empty()) return;
  const auto shared = std::make_shared<const msg::ModelUpdate>(model);
  const std::uint64_t sequence = out.sequence++;
  for (auto& link : out.links) link->push_model(shared, sequence);
}

void NodeRunner::end_outputs() {
  // The links of an output list the sinks on this thread first (for
  // batches, engine.cpp), and such a sink's end may take a while (a monitor
  // that keeps its page up). So every other consumer, of every output,
  // learns of the end first: each output's links in reverse but the first,
  // then the first link of each output.
  std::vector<std::uint64_t> sequences;
  for (auto& out : outputs_) sequences.push_back(out.links.empty() ? 0 : out.sequence++);
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    auto& links = outputs_[k].links;
    for (std::size_t i = links.size(); i > 1; --i) {
      links[i - 1]->push_end(outputs_[k].samples, sequences[k]);
    }
  }
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    if (!outputs_[k].links.empty()) {
      outputs_[k].links.front()->push_end(outputs_[k].samples, sequences[k]);
    }
  }
}

bool NodeRunner::connected(const Input<Samples>& port) const {
  return port.index < inputs_.size() && inputs_[port.index].connected;
}
bool NodeRunner::connected(const Input<Model>& port) const {
  return port.index < inputs_.size() && inputs_[port.index].connected;
}
bool NodeRunner::connected(const Output<Samples>& port) const {
  return port.index < outputs_.size() && !outputs_[port.index].links.empty();
}
bool NodeRunner::connected(const Output<Model>& port) const {
  return port.index < outputs_.size() && !outputs_[port.index].links.empty();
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

void NodeRunner::mark_partial(const std::string& why) {
  shared_.mark_partial("node '" + name_ + "': " + why);
}

void NodeRunner::log(const std::string& line) { shared_.log("[" + name_ + "] " + line); }

QueuedMessage QueueLink::message(QueuedMessage::Kind kind, std::uint64_t sequence) const {
  QueuedMessage m;
  m.kind = kind;
  m.port = port_;
  m.sequence = sequence;
  return m;
}

void QueueLink::push_batch(BatchPtr&& batch, std::uint64_t sequence) {
  QueuedMessage m = message(QueuedMessage::Kind::kBatch, sequence);
  m.batch = std::move(batch);
  queues_.push(std::move(m));
}

void QueueLink::push_model(const ModelPtr& model, std::uint64_t sequence) {
  QueuedMessage m = message(QueuedMessage::Kind::kModel, sequence);
  m.model = model;
  queues_.push(std::move(m));
}

void QueueLink::push_end(std::uint64_t samples, std::uint64_t sequence) {
  QueuedMessage m = message(QueuedMessage::Kind::kEnd, sequence);
  m.samples = samples;
  queues_.push(std::move(m));
}

void QueueLink::push_checkpoint(std::uint64_t id) {
  QueuedMessage m = message(QueuedMessage::Kind::kCheckpoint, 0);
  m.checkpoint = id;
  queues_.push(std::move(m));
}

}  // namespace driftflow
