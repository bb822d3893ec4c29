#pragma once
// What every thread of one graph run shares: the log, the stop signal, the
// output folder and the first error. The engine's node runners and the
// network senders and receivers all report into it; it knows nothing of
// either.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace driftflow {

struct RunResult {
  int exit_code = 0;        // 0 ok, 1 a node failed, 128 + signal when stopped by a signal
  std::string failed_node;  // empty unless a node failed
  std::string error;        // "node 'x': what happened"
  std::size_t threads = 0;  // worker threads the run used (sources, joins, network inputs)
  // "node 'source': replay stopped after N of M samples", one per report of
  // a node whose results cover less than its input; empty for a whole run.
  std::vector<std::string> partial;
  // With checkpoints: the last checkpoint committed for this run (the
  // resumed one when none was committed since), 0 when none ever was.
  std::uint64_t checkpoint_committed = 0;
};

struct RunShared {
  std::function<void(const std::string&)> log;
  const std::atomic<int>* stop_signal = nullptr;
  std::filesystem::path output_dir;
  std::atomic<bool> abort{false};

  // The first failure wins; later ones are consequences of the abort.
  void fail(const std::string& node, const std::string& what);
  // `line` says who and why: "node 'source': replay stopped after ...".
  void mark_partial(const std::string& line);
  bool stopping() const { return stop_signal != nullptr && stop_signal->load() != 0; }
  RunResult result() const;

 private:
  mutable std::mutex mutex_;
  std::string failed_node_;
  std::string error_;
  std::vector<std::string> partial_;
};

}  // namespace driftflow
