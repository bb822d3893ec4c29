#pragma once
// What the network ends see of the run's aligned checkpoints
// (docs/checkpoint.md). A receiver is the source of the stream it
// receives, so it asks when to put the next marker into that stream, and
// learns which checkpoint has been committed, to tell the sender what it
// may forget. A sender hands over its state at a marker once the
// receivers have everything before it for good. The engine's checkpoint
// coordinator implements it; the network threads call it.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace driftflow {

class StreamCheckpoints {
 public:
  virtual ~StreamCheckpoints() = default;
  // The marker to inject after `last`, or 0 when none is due.
  virtual std::uint64_t due(std::uint64_t last) = 0;
  // A marker to inject now, before the interval (the stream is about to
  // end, or has brought half of what its sender keeps): triggered at once
  // when none is in flight; 0 when one is in flight that `last` already
  // is, or when no more checkpoint can be committed (closed()).
  virtual std::uint64_t due_now(std::uint64_t last) = 0;
  virtual std::uint64_t committed() const = 0;
  // The longest time between two checkpoints (--checkpoint-every).
  virtual std::chrono::nanoseconds interval() const = 0;
  // A node has finished: no later checkpoint can be committed.
  virtual bool closed() const = 0;
  // Participant `participant`'s state at marker `id`.
  virtual void deliver(std::size_t participant, std::uint64_t id, std::vector<std::byte> state) = 0;
};

}  // namespace driftflow
