#pragma once
// Buffers for the messages a stream sends over the network, reused instead
// of allocated per message. A network stream's replay buffer keeps up to
// replay_bytes of sent messages (64 MiB by default), so without reuse every
// message is written into fresh pages: one page fault per 4 KiB, which cost
// more than the copy (docs/network.md, "Where the time went"). Buffers come
// from slabs the kernel may back with huge pages and go back to a free list
// when ZeroMQ releases the last reference, on whichever thread that is.
#include <atomic>
#include <cstddef>
#include <mutex>
#include <unordered_map>
#include <vector>
#include <zmq.hpp>

namespace driftflow {

class WireBuffers {
 public:
  // Below this a message is allocated as ZeroMQ does (small, cheap).
  static constexpr std::size_t kMinPooled = 4096;

  WireBuffers() = default;
  WireBuffers(const WireBuffers&) = delete;
  WireBuffers& operator=(const WireBuffers&) = delete;
  // The buffers still referenced (in a replay buffer, in flight) keep their
  // memory until ZeroMQ releases them; the last one frees the pool.
  static void destroy(WireBuffers* pool);

  // A message of `size` bytes whose memory returns here when released.
  zmq::message_t message(std::size_t size);

  std::size_t slab_bytes() const;  // memory taken from the system so far

 private:
  ~WireBuffers();
  static void release(void* data, void* hint);
  void unref();
  std::byte* take(std::size_t block_bytes);

  mutable std::mutex mutex_;
  // Free blocks by size (whole pages): a stream's messages are mostly of
  // one size, so a freed block is taken again by the next message.
  std::unordered_map<std::size_t, std::vector<std::byte*>> free_;
  std::vector<std::pair<std::byte*, std::size_t>> slabs_;
  std::byte* bump_ = nullptr;  // rest of the newest slab
  std::size_t bump_left_ = 0;
  std::atomic<std::size_t> refs_{1};  // the owner, plus one per live buffer
};

// Owns a pool for its creator (the sending link).
struct WireBuffersDeleter {
  void operator()(WireBuffers* pool) const { WireBuffers::destroy(pool); }
};

}  // namespace driftflow
