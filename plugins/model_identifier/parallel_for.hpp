#pragma once
// Runs fn(i) for i in [0, n) on every core: workers take indices from a
// shared counter, so the work is balanced when the items differ in cost.
// The first exception thrown by any fn is rethrown here, after all workers
// have stopped. fn must be safe to call concurrently for different i.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace model_identifier {

// Runs work() on this thread and on helpers, one per further core, at most
// `tasks` threads in all (none when there are no tasks); returns when all
// have returned. work must not throw.
template <typename Work>
void on_every_core(std::size_t tasks, const Work& work) {
  if (tasks == 0) return;
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t helpers = std::min(cores, tasks) - 1;
  std::vector<std::thread> threads;
  threads.reserve(helpers);
  for (std::size_t i = 0; i < helpers; ++i) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
}

template <typename Fn>
void parallel_for(std::size_t n, const Fn& fn) {
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  on_every_core(n, work);
  if (error) std::rethrow_exception(error);
}

}  // namespace model_identifier
