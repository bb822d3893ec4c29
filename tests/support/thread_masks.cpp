#include "thread_masks.hpp"

#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "driftflow/run_thread.hpp"

namespace driftflow::testing {

ThreadMasks thread_masks(int signal) {
  ThreadMasks masks;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream status(task.path() / "status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("SigBlk:", 0) != 0) continue;
      // A hex mask, bit N - 1 for signal N.
      const unsigned long long blocked = std::stoull(line.substr(7), nullptr, 16);
      const long tid = std::stol(task.path().filename().string());
      ((blocked >> (signal - 1)) & 1u ? masks.blocking : masks.taking).push_back(tid);
    }
  }
  return masks;
}

long this_thread_id() { return static_cast<long>(::syscall(SYS_gettid)); }

StopSignalsTaken::StopSignalsTaken() {
  const sigset_t stop = stop_signal_set();
  pthread_sigmask(SIG_UNBLOCK, &stop, &previous_);
}

StopSignalsTaken::~StopSignalsTaken() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

}  // namespace driftflow::testing
