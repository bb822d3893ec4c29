#pragma once
// A line that a failing peer makes a stream say again and again (a sender
// with the wrong server key fails its handshake and reconnects some 60
// times a second): said the first time, then at most once per interval,
// with how many like it were not printed in between, so that the log
// keeps the news and not a flood.
#include <chrono>
#include <map>
#include <optional>
#include <string>

namespace driftflow::net {

class RepeatLimiter {
 public:
  explicit RepeatLimiter(std::chrono::steady_clock::duration interval = std::chrono::seconds(10))
      : interval_(interval) {}

  // The line to print (with the count of those held back since the last
  // one of its kind), or nothing when it repeats within the interval.
  std::optional<std::string> pass(const std::string& line,
                                  std::chrono::steady_clock::time_point now);

 private:
  struct Seen {
    std::chrono::steady_clock::time_point said;
    std::size_t held_back = 0;
  };
  std::chrono::steady_clock::duration interval_;
  std::map<std::string, Seen> seen_;
};

}  // namespace driftflow::net
