#include "engine/input_queues.hpp"

#include <algorithm>
#include <chrono>

namespace driftflow {
namespace {

// How often a blocked push or pop looks at the abort flag.
constexpr auto kAbortPoll = std::chrono::milliseconds(50);

}  // namespace

InputQueues::InputQueues(std::size_t inputs, std::size_t capacity_bytes, const RunShared& shared)
    : capacity_bytes_(capacity_bytes),
      shared_(shared),
      queues_(inputs),
      queued_bytes_(inputs, 0),
      held_(inputs, 0) {}

std::size_t InputQueues::bytes_of(const QueuedMessage& message) {
  return message.batch ? message.batch->values().size_bytes() : sizeof(QueuedMessage);
}

void InputQueues::push(QueuedMessage message) {
  const std::size_t bytes = bytes_of(message);
  const PortIndex port = message.port;
  std::unique_lock lock(mutex_);
  // An empty queue always takes one message, however large.
  while (!queues_[port].empty() && queued_bytes_[port] + bytes > capacity_bytes_) {
    if (shared_.abort) throw Aborted{};
    has_room_.wait_for(lock, kAbortPoll);
  }
  queued_bytes_[port] += bytes;
  queues_[port].push_back(std::move(message));
  lock.unlock();
  has_data_.notify_one();
}

QueuedMessage InputQueues::pop() {
  std::unique_lock lock(mutex_);
  while (true) {
    for (std::size_t k = 0; k < queues_.size(); ++k) {
      const std::size_t port = (next_ + k) % queues_.size();
      if (queues_[port].empty() || held_[port] != 0) continue;
      QueuedMessage message = std::move(queues_[port].front());
      queues_[port].pop_front();
      queued_bytes_[port] -= bytes_of(message);
      next_ = port + 1;
      lock.unlock();
      has_room_.notify_all();
      return message;
    }
    if (shared_.abort) throw Aborted{};
    has_data_.wait_for(lock, kAbortPoll);
  }
}

void InputQueues::hold(PortIndex port) {
  std::lock_guard lock(mutex_);
  held_[port] = 1;
}

void InputQueues::release_all() {
  std::lock_guard lock(mutex_);
  std::fill(held_.begin(), held_.end(), 0);
}

}  // namespace driftflow
