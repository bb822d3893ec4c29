// A line a failing peer repeats (a handshake refused ~60 times a second) is
// said once, then once per interval with how many were held back.
#include "net/repeat_limiter.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

namespace driftflow::net {
namespace {

using namespace std::chrono_literals;

TEST(RepeatLimiter, SaysALineOnceAnIntervalWithHowManyWereHeldBack) {
  RepeatLimiter limiter(10s);
  const auto start = std::chrono::steady_clock::time_point{} + 1h;
  EXPECT_EQ(limiter.pass("handshake failed", start), "handshake failed");
  // 60 a second for 10 s: none printed.
  int printed = 0;
  for (int i = 1; i < 600; ++i) {
    printed += limiter.pass("handshake failed", start + i * 16ms).has_value() ? 1 : 0;
  }
  EXPECT_EQ(printed, 0);
  // Another line is news, said at once.
  EXPECT_EQ(limiter.pass("connection lost", start + 1s), "connection lost");
  // The interval is over: said again, with the count of the interval.
  EXPECT_EQ(limiter.pass("handshake failed", start + 10s),
            "handshake failed (600 times in the last 10 s)");
  // Alone again after a quiet interval: no count.
  EXPECT_EQ(limiter.pass("handshake failed", start + 30s), "handshake failed");
}

}  // namespace
}  // namespace driftflow::net
