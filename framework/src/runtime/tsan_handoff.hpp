#pragma once
// ZeroMQ hands a message buffer from one thread to another through
// lock-free pipes whose atomics ThreadSanitizer cannot see (Debian's libzmq
// is not instrumented), so a buffer written before zmq send and read after
// zmq recv would look like a race. These two calls state that edge to TSan
// on the buffer; in every other build they are empty.
#include <zmq.hpp>

#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#endif

namespace driftflow {

// Before the send of a buffer this thread wrote.
inline void handoff_release([[maybe_unused]] zmq::message_t& message) {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(message.data());
#endif
}

// After the recv, before the first read.
inline void handoff_acquire([[maybe_unused]] zmq::message_t& message) {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(message.data());
#endif
}

}  // namespace driftflow
