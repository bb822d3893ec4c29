#pragma once
// The inputs of a node that runs on a thread of its own (it reads several
// streams): one bounded queue per input, bounded in bytes so a fast
// producer cannot run far ahead and the consumer reads batches that are
// still in cache. A full queue blocks its producer (backpressure); the
// consumer takes from whichever input has data, round robin.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "engine/link.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

struct QueuedMessage {
  enum class Kind { kBatch, kModel, kEnd, kCheckpoint };
  Kind kind = Kind::kBatch;
  PortIndex port = 0;
  std::uint64_t sequence = 0;
  BatchPtr batch;
  ModelPtr model;
  std::uint64_t samples = 0;     // kEnd
  std::uint64_t checkpoint = 0;  // kCheckpoint: the marker's id
};

class InputQueues {
 public:
  InputQueues(std::size_t inputs, std::size_t capacity_bytes, const RunShared& shared);

  // Blocks while the input's queue is full; throws Aborted when the run is
  // aborted meanwhile.
  void push(QueuedMessage message);
  // Blocks until some input has a message; throws Aborted on abort.
  QueuedMessage pop();
  // Aligning a checkpoint: a held input is not read (its producer may fill
  // its queue and wait) until release_all(), once the marker has arrived
  // on every input.
  void hold(PortIndex port);
  void release_all();

 private:
  static std::size_t bytes_of(const QueuedMessage& message);
  const std::size_t capacity_bytes_;
  const RunShared& shared_;
  std::mutex mutex_;
  std::condition_variable has_data_;
  std::condition_variable has_room_;
  std::vector<std::deque<QueuedMessage>> queues_;
  std::vector<std::size_t> queued_bytes_;
  std::vector<char> held_;
  std::size_t next_ = 0;  // round robin
};

// Thrown inside a worker to unwind when another node has failed.
struct Aborted {};

}  // namespace driftflow
