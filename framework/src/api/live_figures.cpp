#include "driftflow/live_figures.hpp"

#include <atomic>
#include <mutex>

namespace driftflow::live {
namespace {

struct Board {
  std::atomic<int> watchers{0};
  std::mutex mutex;
  std::map<std::string, std::string> figures;
};

Board& board() {
  static Board instance;
  return instance;
}

}  // namespace

bool watched() { return board().watchers.load(std::memory_order_relaxed) > 0; }

void publish(const std::string& node, std::string figures_json) {
  Board& b = board();
  if (b.watchers.load(std::memory_order_relaxed) == 0) return;  // the common case, without the lock
  const std::lock_guard lock(b.mutex);
  // Again under the lock: the last Watch may have ended since, and what
  // it leaves must be an empty board for the next run.
  if (b.watchers.load(std::memory_order_relaxed) == 0) return;
  b.figures[node] = std::move(figures_json);
}

Watch::Watch() {
  Board& b = board();
  const std::lock_guard lock(b.mutex);
  b.watchers.fetch_add(1);
}

Watch::~Watch() {
  Board& b = board();
  const std::lock_guard lock(b.mutex);
  if (b.watchers.fetch_sub(1) == 1) b.figures.clear();
}

std::map<std::string, std::string> Watch::figures() const {
  Board& b = board();
  const std::lock_guard lock(b.mutex);
  return b.figures;
}

}  // namespace driftflow::live
