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
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t helpers = n == 0 ? 0 : std::min(cores, n) - 1;
  std::vector<std::thread> threads;
  threads.reserve(helpers);
  for (std::size_t i = 0; i < helpers; ++i) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace model_identifier
