// The kill-and-resume loop the checkpoint tests share: a run
// uninterrupted, the same run killed with SIGKILL at random moments and
// resumed, and the comparison of what the two published.
#pragma once
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace driftflow::checkpoint_test {

// The id of DIR's committed, unfinished checkpoint, or 0.
std::uint64_t committed_id(const std::filesystem::path& dir);

struct KillPlan {
  KillPlan(int kills_, std::string every_, std::chrono::milliseconds latest_)
      : kills(kills_), every(std::move(every_)), latest(latest_) {}
  int kills = 3;
  std::string every = "100ms";
  // Each kill comes at a random moment up to this long after that
  // process's first checkpoint of its own: the kills of one test together
  // take less than the paced run, so each lands before its end.
  std::chrono::milliseconds latest = std::chrono::milliseconds(400);
  // Called before the uninterrupted run ("plain") and before the first
  // killed one ("killed"), and after each one's last run: a processing
  // graph's test starts its capture there and waits for it to end.
  std::function<void(const std::string&scenario)> before, after;
  // Files of OUT that describe the process rather than the results
  // (network.json: the link as the last process saw it): not compared.
  std::set<std::string> not_compared;
};

// Waits for a checkpoint in DIR newer than `last` (one of `child`'s own,
// or the child's end: a failure), kills the child at a random moment up to
// `latest` after it, and sets `last` to the checkpoint committed by then.
::testing::AssertionResult kill_after_own_checkpoint(testing::Child& child,
                                                     const std::filesystem::path& dir,
                                                     std::chrono::milliseconds latest,
                                                     std::mt19937& rng, std::uint64_t& last);

// What OUT folders `plain` and `resumed` published (published_results())
// is the same, file for file, but for the files in `not_compared`.
void expect_same_results(const std::filesystem::path& plain, const std::filesystem::path& resumed,
                         const std::set<std::string>& not_compared = {});

// Runs `graph_args` (the graph and its --set options) once uninterrupted
// into SCRATCH/plain, then into SCRATCH/killed with checkpoints, killed
// `plan.kills` times at random moments and resumed, and compares what the
// two published.
void kill_resume_and_compare(const std::filesystem::path& scratch,
                             const std::vector<std::string>& graph_args, const KillPlan& plan);

}  // namespace driftflow::checkpoint_test
