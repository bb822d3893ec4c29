#pragma once
// The threads of a running graph, started with the stop signals blocked:
// the engine's, the network layer's, and any a plugin starts itself (a
// thread a node starts from its worker inherits the worker's mask; one it
// starts in its constructor, on the thread that builds the nodes, must be
// started with start_run_thread).
#include <pthread.h>
#include <signal.h>

#include <thread>
#include <utility>

namespace driftflow {

// SIGINT, SIGTERM and SIGHUP ask a run to stop; their handler only sets the
// stop flag that sources and network loops read. Landing on a worker, a
// signal would also interrupt whatever system call that worker is in, and
// ZeroMQ reports an interrupted poll or receive as an error (EINTR): the run
// would fail instead of stopping. So every thread of a run starts with them
// blocked (a thread inherits its creator's mask) and the signals go to the
// thread that started the run, which only waits for the others.
inline constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

// kStopSignals as a signal set.
inline sigset_t stop_signal_set() {
  sigset_t set;
  sigemptyset(&set);
  for (int signal : kStopSignals) sigaddset(&set, signal);
  return set;
}

// Blocks the stop signals in the calling thread for its lifetime, then
// restores the mask it found (a run also holds it while it publishes).
class StopSignalsBlocked {
 public:
  StopSignalsBlocked() {
    const sigset_t stop = stop_signal_set();
    pthread_sigmask(SIG_BLOCK, &stop, &previous_);
  }
  ~StopSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  StopSignalsBlocked(const StopSignalsBlocked&) = delete;
  StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

 private:
  sigset_t previous_{};
};

// A std::thread running `function` that takes none of the stop signals;
// the calling thread's mask is as it was when this returns.
template <class Function>
std::thread start_run_thread(Function&& function) {
  const StopSignalsBlocked blocked;
  return std::thread(std::forward<Function>(function));
}

}  // namespace driftflow
