#include "net/repeat_limiter.hpp"

namespace driftflow::net {

std::optional<std::string> RepeatLimiter::pass(const std::string& line,
                                               std::chrono::steady_clock::time_point now) {
  const auto [at, first] = seen_.try_emplace(line, Seen{now, 0});
  if (first) return line;
  Seen& seen = at->second;
  if (now - seen.said < interval_) {
    ++seen.held_back;
    return std::nullopt;
  }
  std::string out = line;
  if (seen.held_back > 0) {
    const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(now - seen.said).count();
    out += " (" + std::to_string(seen.held_back + 1) + " times in the last " +
           std::to_string(seconds) + " s)";
  }
  seen = Seen{now, 0};
  return out;
}

}  // namespace driftflow::net
