// OctaveAllan against closed forms: the non-overlapping Allan variance of
// sequences whose block means are known exactly.
#include "octave_allan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

TEST(OctaveAllan, AlternatingSequenceHasAllItsVarianceAtOneSample) {
  // +1, -1, +1, ...: consecutive samples differ by 2, so AVAR(1) = 4 / 2;
  // every block of 2^k >= 2 samples averages to 0, so AVAR = 0 there.
  monitor::OctaveAllan allan;
  for (int i = 0; i < 1024; ++i) allan.add(i % 2 == 0 ? 1.0 : -1.0);
  const auto curve = allan.curve(3);
  ASSERT_GE(curve.size(), 8u);
  EXPECT_EQ(curve[0].block_samples, 1u);
  EXPECT_EQ(curve[0].pairs, 1023u);
  EXPECT_DOUBLE_EQ(curve[0].adev, std::sqrt(2.0));
  for (std::size_t k = 1; k < curve.size(); ++k) EXPECT_EQ(curve[k].adev, 0.0) << k;
}

TEST(OctaveAllan, RampGivesBlockLengthOverRootTwo) {
  // x_i = c * i: consecutive means of 2^k samples differ by c * 2^k, so
  // ADEV(2^k) = c * 2^k / sqrt(2) (a drift rate's signature, tau^1).
  monitor::OctaveAllan allan;
  const double c = 0.25;
  for (int i = 0; i < 4096; ++i) allan.add(c * i);
  const auto curve = allan.curve(3);
  ASSERT_EQ(curve.size(), 11u);  // 4096 / 2^10 = 4 blocks, 3 pairs; 2^11 has 1 pair
  for (std::size_t k = 0; k < curve.size(); ++k) {
    EXPECT_EQ(curve[k].block_samples, std::uint64_t{1} << k);
    EXPECT_EQ(curve[k].pairs, 4096u / curve[k].block_samples - 1);
    EXPECT_NEAR(curve[k].adev, c * static_cast<double>(1u << k) / std::sqrt(2.0), 1e-9) << k;
  }
}

TEST(OctaveAllan, WhiteNoiseFallsAsOneOverRootTau) {
  // White noise of variance s^2: AVAR(m) = s^2 / m. With 2^20 samples the
  // estimate at m = 64 rests on 16383 pairs: within 5 % (about 4 sigma).
  monitor::OctaveAllan allan;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int i = 0; i < (1 << 20); ++i) allan.add(noise(rng));
  const auto curve = allan.curve(3);
  for (std::size_t k : {0u, 3u, 6u}) {
    const double expected = 2.0 / std::sqrt(static_cast<double>(1u << k));
    EXPECT_NEAR(curve[k].adev, expected, 0.05 * expected) << k;
  }
}

TEST(OctaveAllan, NoCurveBeforeThreePairs) {
  monitor::OctaveAllan allan;
  for (int i = 0; i < 3; ++i) allan.add(i);
  EXPECT_TRUE(allan.curve(3).empty());
  allan.add(3);
  EXPECT_EQ(allan.curve(3).size(), 1u);
}

}  // namespace
