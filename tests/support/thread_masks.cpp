#include "thread_masks.hpp"

#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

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
  sigset_t stop;
  sigemptyset(&stop);
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stop, signal);
  pthread_sigmask(SIG_UNBLOCK, &stop, &previous_);
}

StopSignalsTaken::~StopSignalsTaken() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

}  // namespace driftflow::testing
