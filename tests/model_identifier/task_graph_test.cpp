// run_task_graph (the order of the ARMA warm starts): a task runs only
// after every task it waits for has finished, every task runs once, an
// exception stops the rest and reaches the caller, a cycle is refused.
#include "task_graph.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace model_identifier {
namespace {

TEST(TaskGraph, EveryTaskRunsOnceAfterWhatItWaitsFor) {
  // A grid like the ARMA candidates': (p, q) waits for (p-1, q) and (p, q-1).
  constexpr int kSide = 6;
  std::vector<std::vector<std::size_t>> after(kSide * kSide);
  std::vector<int> priority(after.size());
  for (int p = 0; p < kSide; ++p) {
    for (int q = 0; q < kSide; ++q) {
      const std::size_t i = static_cast<std::size_t>(p * kSide + q);
      if (p > 0) after[i].push_back(i - kSide);
      if (q > 0) after[i].push_back(i - 1);
      priority[i] = p + q;
    }
  }
  std::vector<std::atomic<int>> runs(after.size());
  std::vector<std::atomic<bool>> done(after.size());
  std::atomic<int> violations{0};
  run_task_graph(after, priority, [&](std::size_t i) {
    for (std::size_t j : after[i])
      if (!done[j]) ++violations;
    ++runs[i];
    done[i] = true;
  });
  EXPECT_EQ(violations, 0);
  for (const auto& r : runs) EXPECT_EQ(r, 1);
}

TEST(TaskGraph, AnExceptionStopsTheTasksThatWaitAndReachesTheCaller) {
  const std::vector<std::vector<std::size_t>> after = {{}, {0}, {1}};
  std::atomic<int> ran{0};
  EXPECT_THROW(run_task_graph(after, {0, 0, 0},
                              [&](std::size_t i) {
                                ++ran;
                                if (i == 1) throw std::runtime_error("stopped");
                              }),
               std::runtime_error);
  EXPECT_EQ(ran, 2);  // task 2 waited for the one that threw
}

TEST(TaskGraph, ACycleOrAMissingTaskIsRefused) {
  EXPECT_THROW(run_task_graph({{1}, {0}}, {0, 0}, [](std::size_t) {}), std::logic_error);
  EXPECT_THROW(run_task_graph({{}, {0}, {3, 2}}, {0, 0, 0}, [](std::size_t) {}),
               std::invalid_argument);
  // A cycle behind a task that can run.
  EXPECT_THROW(run_task_graph({{}, {0, 2}, {1}}, {0, 0, 0}, [](std::size_t) {}), std::logic_error);
}

}  // namespace
}  // namespace model_identifier
