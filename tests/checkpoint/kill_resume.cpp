// The shared kill-and-resume loop: every kill comes after a checkpoint of
// the killed process's own, at a random moment (the seed is in the trace).
#include "kill_resume.hpp"

#include <signal.h>

#include <optional>
#include <random>
#include <thread>

#include "checkpoint/snapshot_file.hpp"
#include "checkpoint_cli.hpp"

namespace driftflow::checkpoint_test {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// DIR's snapshot, or none yet.
std::optional<checkpoint::Snapshot> snapshot_in(const fs::path& dir) {
  try {
    return checkpoint::read_snapshot(dir);
  } catch (const std::exception&) {
    return std::nullopt;  // never: the file is replaced whole
  }
}

}  // namespace

std::uint64_t committed_id(const fs::path& dir) {
  const auto snapshot = snapshot_in(dir);
  return snapshot && !snapshot->finished ? snapshot->id : 0;
}

::testing::AssertionResult kill_after_own_checkpoint(testing::Child& child, const fs::path& dir,
                                                     std::chrono::milliseconds latest,
                                                     std::mt19937& rng, std::uint64_t& last) {
  // After a checkpoint of its own (so every resumed run commits too), at
  // a random moment after it.
  if (!testing::wait_until([&] { return committed_id(dir) > last || !testing::running(child); },
                           120s) ||
      !testing::running(child)) {
    return ::testing::AssertionFailure() << "ended before it could be killed:\n"
                                         << testing::read_text(child.log);
  }
  std::uniform_int_distribution<long> moment(0, latest.count());
  std::this_thread::sleep_for(std::chrono::milliseconds(moment(rng)));
  if (!testing::running(child)) {
    return ::testing::AssertionFailure() << "ended before its kill:\n"
                                         << testing::read_text(child.log);
  }
  testing::kill_hard(child);
  const std::uint64_t now = committed_id(dir);
  if (now <= last) {
    // A finished snapshot is committed_id() 0: the run published during
    // the random delay and was still exiting (which takes a while under
    // the sanitizers) when it was found running, so the test's run was too
    // short for its kill.
    if (const auto snapshot = snapshot_in(dir); snapshot && snapshot->finished) {
      return ::testing::AssertionFailure()
             << "it finished and published before its kill: the run is too short for a kill "
                "up to "
             << latest.count() << " ms after its checkpoint\n"
             << testing::read_text(child.log);
    }
    return ::testing::AssertionFailure() << "no checkpoint of its own";
  }
  last = now;
  return ::testing::AssertionSuccess();
}

void expect_same_results(const fs::path& plain, const fs::path& resumed,
                         const std::set<std::string>& not_compared) {
  auto expected = published_results(plain);
  auto got = published_results(resumed);
  for (const auto& name : not_compared) {
    EXPECT_EQ(expected.erase(name), got.erase(name)) << name;
  }
  ASSERT_FALSE(expected.empty());
  for (const auto& [name, text] : expected) {
    ASSERT_TRUE(got.count(name)) << name << " is missing from the resumed run";
    EXPECT_TRUE(got.at(name) == text) << name << " differs from the uninterrupted run's";
  }
  EXPECT_EQ(got.size(), expected.size());
}

void kill_resume_and_compare(const fs::path& scratch, const std::vector<std::string>& graph_args,
                             const KillPlan& plan) {
  const fs::path plain = scratch / "plain", killed = scratch / "killed";
  const fs::path state = scratch / "state";
  auto args = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> all{"run"};
    all.insert(all.end(), graph_args.begin(), graph_args.end());
    all.insert(all.end(), {"--out", out.string()});
    all.insert(all.end(), extra.begin(), extra.end());
    return all;
  };
  if (plan.before) plan.before("plain");
  const auto reference = testing::run_cli(args(plain, {}));
  ASSERT_EQ(reference.exit_code, 0) << reference.out;
  if (plan.after) plan.after("plain");
  if (plan.before) plan.before("killed");

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("kill moments from seed " + std::to_string(seed));
  const auto checkpointed = {"--checkpoint", state.c_str(), "--checkpoint-every",
                             plan.every.c_str()};
  std::uint64_t last = 0;
  for (int k = 0; k < plan.kills; ++k) {
    std::vector<std::string> extra(checkpointed.begin(), checkpointed.end());
    if (k > 0) extra.push_back("--resume");
    const fs::path log = scratch / ("run" + std::to_string(k) + ".log");
    testing::Child child = testing::spawn_cli(args(killed, extra), log);
    ASSERT_TRUE(kill_after_own_checkpoint(child, state, plan.latest, rng, last)) << "run " << k;
  }
  std::vector<std::string> extra(checkpointed.begin(), checkpointed.end());
  extra.push_back("--resume");
  const auto last_run = testing::run_cli(args(killed, extra));
  ASSERT_EQ(last_run.exit_code, 0) << last_run.out;
  if (plan.after) plan.after("killed");
  EXPECT_NE(last_run.out.find("from checkpoint " + std::to_string(last)), std::string::npos)
      << last_run.out;

  expect_same_results(plain, killed, plan.not_compared);
  // The run says it was resumed, and a --resume now has nothing to do.
  const auto manifest = testing::read_json(killed / "run.json");
  EXPECT_EQ(manifest["checkpoint"]["resumed_from"].get<std::uint64_t>(), last);
  const auto again = testing::run_cli(args(killed, extra));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.out.find("finished and published its results"), std::string::npos) << again.out;
}

}  // namespace driftflow::checkpoint_test
