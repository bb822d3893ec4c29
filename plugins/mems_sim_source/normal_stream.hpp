#pragma once
// A reproducible stream of standard normal numbers: std::mt19937_64 (its
// output sequence is fixed by the C++ standard) feeding our own Marsaglia
// polar method. std::normal_distribution is not used on purpose: each
// standard library implements it differently, so the same seed would give
// different samples with libstdc++, libc++ and MSVC.
#include <bit>
#include <cstdint>
#include <istream>
#include <ostream>
#include <random>

#include "portable_math.hpp"

namespace mems_sim {

// splitmix64 finaliser (Steele, Lea, Flood 2014): turns (seed, channel, term)
// into well-separated seeds for independent engines.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed = 0) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits: exact, no rounding involved.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

  // Marsaglia polar method; the second value of each pair is kept for the
  // next call, so the stream does not depend on how calls are batched.
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0, v = 0, s = 0;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * portable_log(s) / s);  // sqrt is exact-rounded
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

  // For checkpoints: the engine in the text form the standard defines for
  // it (its only portable serialization), the kept value by its bits, so
  // that a restored stream goes on with exactly the numbers this one would.
  void save(std::ostream& out) const {
    out << engine_ << ' ' << std::bit_cast<std::uint64_t>(spare_) << ' ' << has_spare_ << ' ';
  }
  void restore(std::istream& in) {
    std::uint64_t spare_bits = 0;
    in >> engine_ >> spare_bits >> has_spare_;
    spare_ = std::bit_cast<double>(spare_bits);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mems_sim
