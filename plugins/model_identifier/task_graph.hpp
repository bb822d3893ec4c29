#pragma once
// Runs tasks that wait for others on every core: task i runs once every
// task in after[i] has finished, ready tasks taken in the order of
// `priority` (higher first, then lower index). The first exception thrown
// by a task stops the rest from starting and is rethrown here, after every
// worker has stopped. Tasks must be safe to run concurrently when neither
// waits for the other; what a task reads from another it must read from
// what that task left when it finished.
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "parallel_for.hpp"

namespace model_identifier {

template <typename Fn>
void run_task_graph(const std::vector<std::vector<std::size_t>>& after,
                    const std::vector<int>& priority, const Fn& fn) {
  const std::size_t n = after.size();
  std::vector<std::size_t> waiting(n);
  std::vector<std::vector<std::size_t>> unblocks(n);
  for (std::size_t i = 0; i < n; ++i) {
    waiting[i] = after[i].size();
    for (std::size_t j : after[i]) {
      if (j >= n) throw std::invalid_argument("run_task_graph: a task waits for no task");
      unblocks[j].push_back(i);
    }
  }
  std::vector<std::size_t> ready;
  for (std::size_t i = 0; i < n; ++i)
    if (waiting[i] == 0) ready.push_back(i);
  if (n > 0 && ready.empty()) throw std::logic_error("run_task_graph: the tasks wait in a cycle");
  // Highest priority last, so that it is popped first.
  const auto before = [&](std::size_t a, std::size_t b) {
    return priority[a] != priority[b] ? priority[a] < priority[b] : a > b;
  };
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t running = 0, finished = 0;
  std::exception_ptr error;
  auto work = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      changed.wait(lock, [&] { return error || finished == n || !ready.empty(); });
      if (error || finished == n) return;
      std::sort(ready.begin(), ready.end(), before);
      const std::size_t task = ready.back();
      ready.pop_back();
      ++running;
      lock.unlock();
      std::exception_ptr thrown;
      try {
        fn(task);
      } catch (...) {
        thrown = std::current_exception();
      }
      lock.lock();
      --running;
      ++finished;
      if (thrown && !error) error = thrown;
      for (std::size_t next : unblocks[task])
        if (--waiting[next] == 0) ready.push_back(next);
      // Nothing ready, nothing running, not all done: a cycle in `after`.
      if (!error && finished < n && ready.empty() && running == 0) {
        error =
            std::make_exception_ptr(std::logic_error("run_task_graph: the tasks wait in a cycle"));
      }
      changed.notify_all();
    }
  };
  on_every_core(n, work);
  if (error) std::rethrow_exception(error);
}

}  // namespace model_identifier
