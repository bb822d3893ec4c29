#include "sample_generator.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>

#ifdef SERIAL_EMULATOR_HAVE_MEMS_SIM
#include "mems_sim.hpp"
#endif

namespace serial_emulator {
namespace {

class Ramp final : public SampleGenerator {
 public:
  Ramp(std::vector<double> base, double step) : base_(std::move(base)), step_(step) {}
  std::size_t channels() const override { return base_.size(); }
  void next(std::span<double> out) override {
    for (std::size_t c = 0; c < base_.size(); ++c) {
      out[c] = base_[c] + static_cast<double>(k_) * step_;
    }
    ++k_;
  }

 private:
  std::vector<double> base_;
  double step_;
  std::uint64_t k_ = 0;
};

// The MXC4005XC at rest: +-2 g range, 12 bits (1024 LSB/g), z axis down.
constexpr double kGravity = 9.80665;
constexpr double kLsb = kGravity / 1024.0;

#ifdef SERIAL_EMULATOR_HAVE_MEMS_SIM
class Accelerometer final : public SampleGenerator {
 public:
  Accelerometer(double rate_hz, std::uint64_t seed)
      : sim_([&] {
          mems_sim::SimConfig c;
          c.sample_rate_hz = rate_hz;
          c.samples = std::uint64_t{1} << 62;
          c.channels = 3;
          c.seed = seed;
          c.white_density = 0.3e-3 * kGravity / std::sqrt(rate_hz / 2);  // ~0.3 mg white noise
          c.ar_drift = {0.0316, 0.2e-3 * kGravity};                      // the study's AR(1) phi
          c.quantization_step = kLsb;
          return c;
        }()) {}
  std::size_t channels() const override { return 3; }
  void next(std::span<double> out) override {
    sim_.generate(out.first(3), 1);
    out[2] -= kGravity;
  }

 private:
  mems_sim::Simulator sim_;
};
#else
class Accelerometer final : public SampleGenerator {
 public:
  Accelerometer(double, std::uint64_t seed) : rng_(seed) {}
  std::size_t channels() const override { return 3; }
  void next(std::span<double> out) override {
    for (int c = 0; c < 3; ++c) {
      const double v = (c == 2 ? -kGravity : 0.0) + noise_(rng_);
      out[c] = std::round(v / kLsb) * kLsb;
    }
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 0.3e-3 * kGravity};
};
#endif

class CsvReplay final : public SampleGenerator {
 public:
  CsvReplay(const std::string& path, const std::vector<std::size_t>& columns, char delimiter,
            std::size_t skip_lines)
      : channels_(columns.size()) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open CSV " + path);
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (number <= skip_lines || line.empty() || line == "\r") continue;
      std::vector<std::string_view> fields;
      std::string_view rest(line);
      for (;;) {
        const auto cut = rest.find(delimiter);
        fields.push_back(rest.substr(0, cut));
        if (cut == std::string_view::npos) break;
        rest.remove_prefix(cut + 1);
      }
      // `columns` are 0-based (serial::parse_columns); messages say them 1-based.
      for (auto col : columns) {
        double v = 0;
        if (col >= fields.size()) {
          throw std::runtime_error(path + ":" + std::to_string(number) + ": no column " +
                                   std::to_string(col + 1));
        }
        auto f = fields[col];
        while (!f.empty() && (f.front() == ' ' || f.front() == '+')) f.remove_prefix(1);
        while (!f.empty() && (f.back() == ' ' || f.back() == '\r')) f.remove_suffix(1);
        const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
        if (r.ec != std::errc()) {
          throw std::runtime_error(path + ":" + std::to_string(number) + ": column " +
                                   std::to_string(col + 1) + " is not a number");
        }
        values_.push_back(v);
      }
    }
    if (values_.empty()) throw std::runtime_error("CSV " + path + " has no data rows");
  }
  std::size_t channels() const override { return channels_; }
  void next(std::span<double> out) override {
    for (std::size_t c = 0; c < channels_; ++c) out[c] = values_[pos_ + c];
    pos_ = (pos_ + channels_) % values_.size();  // loop the recording
  }

 private:
  std::size_t channels_;
  std::vector<double> values_;
  std::size_t pos_ = 0;
};

}  // namespace

std::unique_ptr<SampleGenerator> make_ramp(std::vector<double> base, double step) {
  return std::make_unique<Ramp>(std::move(base), step);
}
std::unique_ptr<SampleGenerator> make_accelerometer(double rate_hz, std::uint64_t seed) {
  return std::make_unique<Accelerometer>(rate_hz, seed);
}
std::unique_ptr<SampleGenerator> make_csv_replay(const std::string& path,
                                                 std::vector<std::size_t> columns, char delimiter,
                                                 std::size_t skip_lines) {
  return std::make_unique<CsvReplay>(path, columns, delimiter, skip_lines);
}

}  // namespace serial_emulator
