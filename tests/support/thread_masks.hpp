#pragma once
// Which threads of this process block a signal and which take it, from the
// kernel's view of each (/proc/self/task/TID/status, SigBlk).
#include <signal.h>

#include <vector>

namespace driftflow::testing {

struct ThreadMasks {
  std::vector<long> blocking;  // thread ids
  std::vector<long> taking;
};

ThreadMasks thread_masks(int signal);

// The calling thread's id, as /proc/self/task names it.
long this_thread_id();

// SIGINT, SIGTERM and SIGHUP unblocked in the calling thread for its
// lifetime, whatever mask the test was started with (a mask survives
// exec), so that a thread it starts shows whether it blocks them itself.
class StopSignalsTaken {
 public:
  StopSignalsTaken();
  ~StopSignalsTaken();
  StopSignalsTaken(const StopSignalsTaken&) = delete;
  StopSignalsTaken& operator=(const StopSignalsTaken&) = delete;

 private:
  sigset_t previous_{};
};

}  // namespace driftflow::testing
