// The state helpers every plugin's checkpoint uses (driftflow/state.hpp):
// what they write reads back the same, and what a damaged or foreign state
// holds is refused before it is believed or allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "driftflow/state_buffer.hpp"

namespace driftflow {
namespace {

TEST(State, ValuesTextsAndFlagsReadBackAsWritten) {
  StateBuffer out;
  out.value<std::uint64_t>(42);
  out.values(std::vector<double>{1.5, -0.0, std::numeric_limits<double>::infinity()});
  out.text("m/s^2");
  out.flag(true);
  out.flag(false);
  StateBytesReader in(out.bytes());
  EXPECT_EQ(in.value<std::uint64_t>(), 42u);
  const auto values = in.values<double>();
  ASSERT_EQ(values.size(), 3u);
  EXPECT_EQ(values[0], 1.5);
  EXPECT_TRUE(std::signbit(values[1]));
  EXPECT_TRUE(std::isinf(values[2]));
  EXPECT_EQ(in.text(), "m/s^2");
  EXPECT_TRUE(in.flag("first"));
  EXPECT_FALSE(in.flag("second"));
  EXPECT_EQ(in.remaining(), 0u);
}

TEST(State, AFlagOtherThanZeroOrOneIsRefusedNamed) {
  StateBuffer out;
  out.value<std::uint8_t>(7);
  StateBytesReader in(out.bytes());
  try {
    (void)in.flag("the ended flag");
    FAIL() << "a flag of 7 was read";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "saved state: the ended flag is 7, not 0 or 1");
  }
}

TEST(State, ACountTheRemainingBytesCannotHoldIsRefusedBeforeAnyAllocation) {
  StateBuffer out;
  out.value<std::uint64_t>(1'000'000);  // items of at least 8 bytes, and 16 bytes follow
  out.value<std::uint64_t>(1);
  out.value<std::uint64_t>(2);
  StateBytesReader in(out.bytes());
  try {
    (void)in.count(8, "producers");
    FAIL() << "a count of 10^6 was believed";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "saved state is shorter than the 1000000 producers it announces");
  }
  StateBuffer fits;
  fits.value<std::uint64_t>(2);
  fits.value<std::uint64_t>(1);
  fits.value<std::uint64_t>(2);
  StateBytesReader ok(fits.bytes());
  EXPECT_EQ(ok.count(8, "producers"), 2u);
  // values<T>() bounds its own count the same way, and a read past the
  // end says how much was there.
  StateBuffer lying;
  lying.value<std::uint64_t>(std::numeric_limits<std::uint64_t>::max());
  StateBytesReader run(lying.bytes());
  EXPECT_THROW((void)run.values<double>(), std::runtime_error);
  StateBytesReader short_read(fits.bytes());
  (void)short_read.value<std::uint64_t>();
  (void)short_read.value<std::uint64_t>();
  (void)short_read.value<std::uint64_t>();
  EXPECT_THROW((void)short_read.value<std::uint8_t>(), std::runtime_error);
}

}  // namespace
}  // namespace driftflow
