#pragma once
// A node is one instance of a plugin in a graph. It sees batches, models
// and its parameters, never sockets or threads: the engine calls it from
// whichever worker runs it (never from two at once) and hands what it
// emits to every consumer of the output stream. Threads a node starts
// itself it starts with start_run_thread (driftflow/run_thread.hpp).
//
// Call order, per node:
//   source (no inputs): produce() until it returns false or stop is
//     requested, then finish().
//   filter / sink: on_batch() / on_model() per message, on_input_end() per
//     input as it ends, finish() when every input has ended.
// Then the engine ends every output. An exception thrown from any of these
// stops the whole graph; the error is reported with the node's name.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "driftflow/batch.hpp"
#include "driftflow/messages.pb.h"
#include "driftflow/ports.hpp"
#include "driftflow/state.hpp"

namespace driftflow {

class Context {
 public:
  virtual ~Context() = default;

  // A batch to fill and emit on `port`: `samples` x `channels` values, not
  // initialized; rate, unit and label as set on it (the first batch of a
  // stream fixes them).
  virtual OutputBatch allocate(const Output<Samples>& port, std::size_t samples,
                               std::uint32_t channels) = 0;
  // A writable batch equal to `in` (metadata and values), for a kernel
  // that rewrites samples where they are: `in`'s own storage when this
  // node holds the only reference to it (then `in` and the result share
  // memory: read in[i] before writing out[i], never later samples, and
  // do not read `in` once the result is emitted), a pooled copy otherwise.
  virtual OutputBatch modify(const Output<Samples>& port, const Batch& in) = 0;
  // A batch with `in`'s metadata and sample count, values not initialized
  // (never shares `in`'s memory).
  virtual OutputBatch allocate_like(const Output<Samples>& port, const Batch& in) = 0;

  virtual void emit(const Output<Samples>& port, OutputBatch batch) = 0;
  // Sends a batch this node received (or holds) unchanged, without a copy;
  // the node may go on reading it.
  virtual void forward(const Output<Samples>& port, const Batch& batch) = 0;
  virtual void emit(const Output<Model>& port, const msg::ModelUpdate& model) = 0;

  // True when a port is wired: an input fed by a stream, or an output with
  // at least one consumer (lets a node skip work for an output nobody
  // reads, or wait for an optional input that will deliver).
  virtual bool connected(const Input<Samples>& port) const = 0;
  virtual bool connected(const Input<Model>& port) const = 0;
  virtual bool connected(const Output<Samples>& port) const = 0;
  virtual bool connected(const Output<Model>& port) const = 0;

  // Folder for result files of this graph run (created on first call).
  virtual const std::filesystem::path& output_dir() = 0;
  // Set by Ctrl-C / SIGTERM: a source should return false from produce().
  virtual bool stop_requested() const = 0;
  // The run's results cover less than this node's input, e.g. "replay
  // stopped after 3000 of 12000 samples": the run is then published as
  // partial, with `why` in run.json and in every JSON result. A live source
  // that a stop ends has nothing to report (that is its normal end).
  virtual void mark_partial(const std::string& why) = 0;
  // One line on stderr, prefixed with the node name.
  virtual void log(const std::string& line) = 0;
  virtual const std::string& node_name() const = 0;
};

class Node {
 public:
  virtual ~Node() = default;
  // Sources: emit zero or more batches; return false at end of stream.
  virtual bool produce(Context& /*ctx*/) { return false; }
  // `port` is the input's index (compare with `port == kIn`). A node that
  // keeps a batch past the call holds a BatchPtr to it (BatchPtr(&batch)),
  // which shares it without a copy.
  virtual void on_batch(PortIndex /*port*/, const Batch& /*batch*/, Context& /*ctx*/) {}
  virtual void on_model(PortIndex /*port*/, const msg::ModelUpdate& /*model*/, Context& /*ctx*/) {}
  virtual void on_input_end(PortIndex /*port*/, Context& /*ctx*/) {}
  // Everything has arrived: flush buffers, write result files.
  virtual void finish(Context& /*ctx*/) {}

  // Checkpoints (docs/checkpoint.md). A node that can save and restore its
  // state says so; the engine refuses to checkpoint a graph with a node
  // that cannot, and names it.
  virtual bool can_checkpoint() const { return false; }
  // Called between two messages, once the checkpoint marker has arrived on
  // every input (a source: between two produce() calls): write everything
  // the rest of the run depends on, so that restore() and the remaining
  // input give exactly the results of a run that never stopped. A sink
  // first makes what it has written durable (flush, fsync) and saves how
  // much that is; a source saves its position.
  virtual void save(StateWriter& /*out*/, Context& /*ctx*/) {}
  // Called once, before the first produce() / on_batch(), with the bytes
  // save() wrote in an earlier process of the same graph: a source goes on
  // from the saved position, a sink cuts its output back to the saved
  // length and appends from there.
  virtual void restore(StateReader& /*in*/, Context& /*ctx*/) {}
};

}  // namespace driftflow
