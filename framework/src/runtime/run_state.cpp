#include "runtime/run_state.hpp"

namespace driftflow {

void RunShared::fail(const std::string& node, const std::string& what) {
  {
    std::lock_guard lock(mutex_);
    if (failed_node_.empty()) {
      failed_node_ = node;
      error_ = "node '" + node + "': " + what;
    }
  }
  abort = true;
}

void RunShared::mark_partial(const std::string& line) {
  std::lock_guard lock(mutex_);
  partial_.push_back(line);
}

RunResult RunShared::result() const {
  std::lock_guard lock(mutex_);
  RunResult result;
  result.partial = partial_;
  if (!failed_node_.empty()) {
    result.exit_code = 1;
    result.failed_node = failed_node_;
    result.error = error_;
  } else if (stopping()) {
    result.exit_code = 128 + stop_signal->load();
  }
  return result;
}

}  // namespace driftflow
