#pragma once
// The per-node half of the engine: the Context a node talks to, its inputs
// (with the checks every stream gets) and outputs (with their batch pools
// and links), and the calls a worker makes into it. A runner is driven by
// exactly one thread: its own (a source, or a node with a queue per
// input) or its producer's (a fused chain, through DirectLink).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "driftflow/units.hpp"
#include "engine/checkpoint_coordinator.hpp"
#include "engine/engine.hpp"
#include "engine/input_queues.hpp"
#include "engine/link.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

// A node's error, on its way up through the producers' frames of a fused
// chain to the worker that reports it. Not a std::exception, so a plugin
// that catches those around emit() cannot swallow a consumer's failure.
struct NodeFailure {
  std::string node;
  std::string what;
};

class NodeRunner final : public Context {
 public:
  NodeRunner(const ResolvedNode& node, NodeInstance instance, RunShared& shared);
  ~NodeRunner() override;

  const std::string& name() const { return name_; }
  // Reads no stream: runs produce() on a thread of its own (a filter
  // whose inputs are all unconnected just finishes).
  bool is_source() const { return connected_inputs() == 0; }
  std::size_t connected_inputs() const;
  bool can_checkpoint() const { return instance_.node->can_checkpoint(); }

  void add_input(PortIndex port, const std::string& name, const ResolvedStream& stream);
  void add_link(PortIndex output, const std::string& stream, std::unique_ptr<Link> link);
  void declare_output(PortIndex output, const std::string& stream);
  // For a node with a thread of its own: the queues its producers push to.
  InputQueues& make_queues(std::size_t capacity_bytes);
  InputQueues* queues() { return queues_.get(); }

  // Worker bodies; never throw (errors go to RunShared::fail).
  void run_source();
  void run_queued();

  // Called by links, on the thread that drives this runner.
  void deliver_batch(PortIndex port, BatchPtr&& batch, std::uint64_t sequence);
  void deliver_model(PortIndex port, const ModelPtr& model, std::uint64_t sequence);
  void deliver_end(PortIndex port, std::uint64_t sequence);
  void deliver_checkpoint(PortIndex port, std::uint64_t id);

  // Checkpoints (node_checkpoint.cpp): this runner is node `index` of
  // `coordinator`'s run.
  void take_part_in_checkpoints(CheckpointCoordinator& coordinator, std::size_t index);
  // Before any thread starts: the engine's counters and the node's state
  // from a committed checkpoint (bytes as take_checkpoint() gave them).
  void restore_state(std::span<const std::byte> state);

  // Nodes, and the batches queued for them, go first at the end of a run:
  // they may hold batches of other runners' pools.
  void destroy_node() {
    instance_ = NodeInstance();
    current_.reset();
    queues_.reset();
  }
  // The pools leave with the caller, who destroys them after every runner,
  // so no batch ever returns to a pool that is gone.
  void release_pools(std::vector<std::unique_ptr<BatchPool>>& into) {
    for (auto& out : outputs_) into.push_back(std::move(out.pool));
  }

  // Context
  OutputBatch allocate(const Output<Samples>& port, std::size_t samples,
                       std::uint32_t channels) override;
  OutputBatch modify(const Output<Samples>& port, const Batch& in) override;
  OutputBatch allocate_like(const Output<Samples>& port, const Batch& in) override;
  void emit(const Output<Samples>& port, OutputBatch batch) override;
  void forward(const Output<Samples>& port, const Batch& batch) override;
  void emit(const Output<Model>& port, const msg::ModelUpdate& model) override;
  bool connected(const Input<Samples>& port) const override;
  bool connected(const Input<Model>& port) const override;
  bool connected(const Output<Samples>& port) const override;
  bool connected(const Output<Model>& port) const override;
  const std::filesystem::path& output_dir() override;
  bool stop_requested() const override;
  void mark_partial(const std::string& why) override;
  void log(const std::string& line) override;
  const std::string& node_name() const override { return name_; }

 private:
  struct InputState {
    std::string name;
    std::string stream;
    MessageKind kind = MessageKind::kBatch;
    bool connected = false;
    bool ended = false;
    std::uint64_t expected_sequence = 0;
    // What every batch of a stream keeps: fixed by its first batch,
    // checked here once so no plugin has to.
    bool shaped = false;
    std::uint32_t channels = 0;
    double sample_rate_hz = 0;
    std::string unit;
    // The first batch's unit is checked against what validation found
    // (expected_unit), or, where it could not know (a received stream
    // whose binding names no unit), against what the port accepts.
    UnitClasses accepts_units = kAnyUnit;
    std::optional<std::string> expected_unit;
    std::string unit_hint;
    std::optional<PortIndex> same_unit_as;  // PortSpec::same_unit_as
    std::string converts_to;                // the unit PortSpec::converts_to names, if given
    std::uint64_t checkpoint_seen = 0;      // the last marker that arrived here
  };
  struct OutputState {
    std::string name;
    std::string stream;
    MessageKind kind = MessageKind::kBatch;
    std::vector<std::unique_ptr<Link>> links;
    std::uint64_t sequence = 0;
    std::uint64_t samples = 0;
    bool may_emit_non_finite = false;  // PortSpec::may_emit_non_finite
    std::unique_ptr<BatchPool> pool = std::make_unique<BatchPool>();
  };

  InputState& input(PortIndex port, const char* what);
  OutputState& output(PortIndex port, MessageKind kind);
  std::string where(const InputState& input) const;
  void check_sequence(InputState& input, std::uint64_t sequence);
  void check_stream_constants(InputState& input, const Batch& batch);
  void check_unit(const InputState& input) const;
  void send(OutputState& output, BatchPtr&& batch);
  void refuse_non_finite(const OutputState& output, const OutputBatch& batch) const;
  void end_outputs();
  void input_ended(InputState& input, PortIndex port);
  // Checkpoint marker `id` has reached every open input (a source: it is
  // due): save, hand the state over, pass the marker on.
  void take_checkpoint(std::uint64_t id);
  void take_checkpoint_when_aligned();
  void inject_due_checkpoint();
  void finished_for_checkpoints();
  // Runs one call into the node; its exceptions become this node's failure.
  template <class Call>
  void guarded(Call&& call) {
    try {
      call();
    } catch (const NodeFailure&) {
      throw;  // a consumer's, passing through
    } catch (const Aborted&) {
      throw;
    } catch (const std::exception& e) {
      throw NodeFailure{name_, e.what()};
    } catch (...) {
      throw NodeFailure{name_, "unknown exception"};
    }
  }

  std::string name_;
  NodeInstance instance_;
  RunShared& shared_;
  std::vector<InputState> inputs_;
  std::vector<OutputState> outputs_;
  std::size_t open_inputs_ = 0;
  std::unique_ptr<InputQueues> queues_;
  // The batch being delivered: modify() may take it over when it is the
  // only reference left.
  BatchPtr current_;
  std::filesystem::path output_dir_;
  bool output_dir_ready_ = false;
  CheckpointCoordinator* checkpoints_ = nullptr;
  std::size_t checkpoint_index_ = 0;
  std::uint64_t checkpoint_last_ = 0;      // the last marker taken (a source: injected)
  std::uint64_t checkpoint_aligning_ = 0;  // the marker being aligned, 0 when none
};

// The consumer runs on the producer's thread.
class DirectLink final : public Link {
 public:
  DirectLink(NodeRunner& consumer, PortIndex port) : consumer_(consumer), port_(port) {}
  void push_batch(BatchPtr&& batch, std::uint64_t sequence) override {
    consumer_.deliver_batch(port_, std::move(batch), sequence);
  }
  void push_model(const ModelPtr& model, std::uint64_t sequence) override {
    consumer_.deliver_model(port_, model, sequence);
  }
  void push_end(std::uint64_t /*samples*/, std::uint64_t sequence) override {
    consumer_.deliver_end(port_, sequence);
  }
  void push_checkpoint(std::uint64_t id) override { consumer_.deliver_checkpoint(port_, id); }

 private:
  NodeRunner& consumer_;
  PortIndex port_;
};

// The consumer has a thread of its own, reading its input queues.
class QueueLink final : public Link {
 public:
  QueueLink(InputQueues& queues, PortIndex port) : queues_(queues), port_(port) {}
  void push_batch(BatchPtr&& batch, std::uint64_t sequence) override;
  void push_model(const ModelPtr& model, std::uint64_t sequence) override;
  void push_end(std::uint64_t samples, std::uint64_t sequence) override;
  void push_checkpoint(std::uint64_t id) override;

 private:
  QueuedMessage message(QueuedMessage::Kind kind, std::uint64_t sequence) const;
  InputQueues& queues_;
  PortIndex port_;
};

}  // namespace driftflow
