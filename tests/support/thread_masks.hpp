#pragma once
// Which threads of this process block a signal and which take it, from the
// kernel's view of each (/proc/self/task/TID/status, SigBlk).
#include <vector>

namespace driftflow::testing {

struct ThreadMasks {
  std::vector<long> blocking;  // thread ids
  std::vector<long> taking;
};

ThreadMasks thread_masks(int signal);

// The calling thread's id, as /proc/self/task names it.
long this_thread_id();

}  // namespace driftflow::testing
