#include "mems_sim.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <locale>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace mems_sim {

double phi_from_correlation_time(double correlation_time_s, double sample_rate_hz) {
  if (!(correlation_time_s > 0.0) || !(sample_rate_hz > 0.0)) {
    throw std::invalid_argument("correlation time and sample rate must be > 0");
  }
  return portable_exp(-1.0 / (sample_rate_hz * correlation_time_s));
}

std::uint64_t term_seed(std::uint64_t seed, unsigned channel, std::uint64_t term) {
  // Two rounds so that nearby seeds, channels and terms land far apart.
  return splitmix64(splitmix64(seed) ^ (static_cast<std::uint64_t>(channel) << 8 | term));
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void validate_gm(const GaussMarkov& gm, const std::string& name) {
  require(std::isfinite(gm.phi) && gm.phi > -1.0 && gm.phi < 1.0,
          name + ": phi must be in (-1, 1), got " + std::to_string(gm.phi));
  require(std::isfinite(gm.sigma) && gm.sigma >= 0.0,
          name + ": sigma must be >= 0, got " + std::to_string(gm.sigma));
}

// `prefix` is "" for the accelerometer model (whose messages name the
// plugin's parameters as before gyro channels existed) and "gyro_" for the
// gyro model, so every message names the parameter to fix.
void validate_model(const ChannelModel& m, const std::string& prefix) {
  require(std::isfinite(m.bias), prefix + "bias must be finite");
  require(std::isfinite(m.white_density) && m.white_density >= 0.0,
          prefix + "white_density must be >= 0");
  validate_gm(m.ar_drift, prefix + "ar drift");
  require(
      m.bias_instability.size() <= kMaxGaussMarkovTerms,
      "at most " + std::to_string(kMaxGaussMarkovTerms) + " " + prefix + "bias-instability terms");
  for (std::size_t j = 0; j < m.bias_instability.size(); ++j) {
    validate_gm(m.bias_instability[j], prefix + "bias-instability term " + std::to_string(j + 1));
  }
  require(std::isfinite(m.bias_instability_coefficient) && m.bias_instability_coefficient >= 0.0,
          prefix + "bias_instability (coefficient B) must be >= 0, got " +
              std::to_string(m.bias_instability_coefficient));
  const CorrelationBand& band = m.bias_instability_band;
  require(std::isfinite(band.shortest_s) && band.shortest_s > 0.0,
          prefix + "bias_instability_band_s: the shortest correlation time must be > 0, got " +
              std::to_string(band.shortest_s));
  require(std::isfinite(band.longest_s) && band.longest_s > band.shortest_s &&
              std::isfinite(band.longest_s / band.shortest_s),
          prefix + "bias_instability_band_s: the longest correlation time must be finite and " +
              "above the shortest, got " + std::to_string(band.shortest_s) + ", " +
              std::to_string(band.longest_s));
  require(std::isfinite(m.rate_random_walk) && m.rate_random_walk >= 0.0,
          prefix + "rate_random_walk must be >= 0");
  require(std::isfinite(m.rate_ramp), prefix + "rate_ramp must be finite");
  require(std::isfinite(m.quantization_step) && m.quantization_step >= 0.0,
          prefix + "quantization_step must be >= 0");
}

}  // namespace

void validate(const SimConfig& c) {
  require(std::isfinite(c.sample_rate_hz) && c.sample_rate_hz > 0.0,
          "sample_rate_hz must be > 0, got " + std::to_string(c.sample_rate_hz));
  require(c.channels >= 1 && c.channels <= kMaxChannels,
          "channels must be in [1, " + std::to_string(kMaxChannels) + "], got " +
              std::to_string(c.channels));
  require(c.gyro_channels <= kMaxGyroChannels, "gyro_channels must be in [0, " +
                                                   std::to_string(kMaxGyroChannels) + "], got " +
                                                   std::to_string(c.gyro_channels));
  validate_model(c, "");
  validate_model(c.gyro, "gyro_");
  const Pendulum& p = c.pendulum;
  require(std::isfinite(p.x0) && std::isfinite(p.alpha) && std::isfinite(p.omega) &&
              std::isfinite(p.phase),
          "pendulum parameters must be finite");
  require(p.alpha >= 0.0, "pendulum_alpha must be >= 0");
}

void validate_batch_size(const SimConfig& c, std::uint64_t batch_size) {
  const std::uint64_t total = c.total_channels();
  // Compared by division, so a huge batch_size cannot wrap the product.
  if (batch_size >= 1 && total >= 1 && batch_size <= kMaxBatchValues / total) return;
  const std::string values = total >= 1 && batch_size > ~std::uint64_t{0} / total
                                 ? "more than 2^64"
                                 : std::to_string(batch_size * total);
  throw std::invalid_argument(
      "batch_size " + std::to_string(batch_size) + " x (channels " + std::to_string(c.channels) +
      " + gyro_channels " + std::to_string(c.gyro_channels) + ") = " + values +
      " values per batch; it must be in [1, " + std::to_string(kMaxBatchValues) +
      "]: lower batch_size or the channel count");
}

std::string stream_unit(const SimConfig& c, const std::string& unit, const std::string& gyro_unit) {
  if (c.gyro_channels == 0) return unit;
  require(unit.find(',') == std::string::npos,
          "unit '" + unit + "' contains ',', which separates the per-channel units");
  require(gyro_unit.find(',') == std::string::npos,
          "gyro_unit '" + gyro_unit + "' contains ',', which separates the per-channel units");
  std::string joined;
  for (unsigned ch = 0; ch < c.total_channels(); ++ch) {
    if (ch > 0) joined += ',';
    joined += ch < c.channels ? unit : gyro_unit;
  }
  return joined;
}

std::vector<GaussMarkov> bias_instability_bank(double coefficient, const CorrelationBand& band,
                                               double sample_rate_hz) {
  if (coefficient == 0.0) return {};
  // portable_log, not log2: the count and the spacing feed the samples.
  const double log_ratio = portable_log(band.longest_s / band.shortest_s);
  // The 1e-9 keeps a band of a whole number of octaves at that many steps.
  const double steps = std::ceil(kBankTermsPerOctave * log_ratio / std::numbers::ln2 - 1e-9);
  const std::size_t n = std::min(kMaxBankTerms, static_cast<std::size_t>(std::max(1.0, steps)) + 1);
  const double log_step = log_ratio / static_cast<double>(n - 1);
  // Spectrum of the sum ~ sigma^2 / (2 ln(r) f) = B^2 / (2 pi f): docs/noise_model.md.
  const double sigma = coefficient * std::sqrt(log_step / std::numbers::pi);
  std::vector<GaussMarkov> bank;
  bank.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double tau_s = i + 1 == n
                             ? band.longest_s
                             : band.shortest_s * portable_exp(static_cast<double>(i) * log_step);
    bank.push_back({phi_from_correlation_time(tau_s, sample_rate_hz), sigma});
  }
  return bank;
}

Simulator::GmState Simulator::make_gm(const GaussMarkov& model, std::uint64_t seed) {
  GmState gm;
  gm.model = model;
  gm.innovation_std = model.sigma * std::sqrt(1.0 - model.phi * model.phi);
  gm.normal = NormalStream(seed);
  // Start in the stationary distribution, so the record has no warm-up.
  gm.x = model.sigma * gm.normal.next();
  return gm;
}

double Simulator::step(GmState& gm) {
  gm.x = gm.model.phi * gm.x + gm.innovation_std * gm.normal.next();
  return gm.x;
}

Simulator::Group Simulator::make_group(const ChannelModel& model, bool pendulum) const {
  Group g;
  g.white_std = model.white_density * std::sqrt(config_.sample_rate_hz);
  g.rrw_step_std = model.rate_random_walk / std::sqrt(config_.sample_rate_hz);
  g.bank = bias_instability_bank(model.bias_instability_coefficient, model.bias_instability_band,
                                 config_.sample_rate_hz);
  g.pendulum = pendulum;
  return g;
}

Simulator::Simulator(SimConfig config) : config_(std::move(config)) {
  validate(config_);
  groups_[0] = make_group(config_, true);
  groups_[1] = make_group(config_.gyro, false);
  const std::uint64_t seed = config_.seed;
  channels_.reserve(config_.total_channels());
  for (unsigned c = 0; c < config_.total_channels(); ++c) {
    const ChannelModel& model = config_.model_of(c);
    const Group& group = groups_[c < config_.channels ? 0 : 1];
    ChannelState ch;
    ch.white = NormalStream(term_seed(seed, c, kWhiteTerm));
    ch.ar = make_gm(model.ar_drift, term_seed(seed, c, kArTerm));
    ch.rrw = NormalStream(term_seed(seed, c, kRrwTerm));
    for (std::size_t j = 0; j < model.bias_instability.size(); ++j) {
      ch.gm.push_back(make_gm(model.bias_instability[j], term_seed(seed, c, kFirstGmTerm + j)));
    }
    for (std::size_t j = 0; j < group.bank.size(); ++j) {
      ch.bank.push_back(make_gm(group.bank[j], term_seed(seed, c, kFirstBankTerm + j)));
    }
    channels_.push_back(std::move(ch));
  }
}

std::size_t Simulator::generate(std::span<double> out, std::size_t count) {
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(count, remaining()));
  const std::size_t nch = config_.total_channels();
  if (out.size() < n * nch) {
    throw std::invalid_argument("generate: output span holds " + std::to_string(out.size()) +
                                " values, needs " + std::to_string(n * nch));
  }
  const double fs = config_.sample_rate_hz;
  const Pendulum& p = config_.pendulum;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t k = produced_ + i;
    double pendulum = 0.0;
    if (p.x0 != 0.0) {
      const double t = static_cast<double>(k) / fs;
      pendulum = p.x0 * std::exp(-p.alpha * t) * std::cos(p.omega * t + p.phase);
    }
    for (std::size_t c = 0; c < nch; ++c) {
      ChannelState& ch = channels_[c];
      const bool accel = c < config_.channels;
      const ChannelModel& m = accel ? config_ : config_.gyro;
      const Group& g = groups_[accel ? 0 : 1];
      // The order of the additions is part of the bit-exact model.
      double y = g.pendulum ? m.bias + pendulum : m.bias;
      if (g.white_std > 0.0) y += g.white_std * ch.white.next();
      if (m.ar_drift.sigma > 0.0) y += step(ch.ar);
      for (GmState& gm : ch.gm) y += step(gm);
      for (GmState& gm : ch.bank) y += step(gm);
      if (g.rrw_step_std > 0.0) {
        ch.rrw_value += g.rrw_step_std * ch.rrw.next();
        y += ch.rrw_value;
      }
      if (m.rate_ramp != 0.0) y += m.rate_ramp * (static_cast<double>(k) / fs);
      const double q = m.quantization_step;
      if (q > 0.0) y = q * std::round(y / q);  // round half away from zero
      out[i * nch + c] = y;
    }
  }
  produced_ += n;
  return n;
}

namespace {

constexpr const char* kStateTag = "mems_sim_state_1";

// Doubles by their bits: decimal text of a double need not read back to it.
void save_double(std::ostream& out, double x) { out << std::bit_cast<std::uint64_t>(x) << ' '; }
double restore_double(std::istream& in) {
  std::uint64_t bits = 0;
  in >> bits;
  return std::bit_cast<double>(bits);
}

// The count a saved list had; it must be the one the config gives.
void expect_count(std::istream& in, std::size_t want, const std::string& what) {
  std::size_t count = 0;
  in >> count;
  if (!in || count != want) {
    throw std::runtime_error("simulator state has " + std::to_string(count) + " " + what +
                             " where the parameters give " + std::to_string(want) +
                             " (saved with other parameters?)");
  }
}

}  // namespace

std::string Simulator::save_state() const {
  std::ostringstream out;
  // The classic locale: a global one with digit grouping would write
  // numbers the restoring stream may not read back.
  out.imbue(std::locale::classic());
  out << kStateTag << ' ' << produced_ << ' ' << channels_.size() << '\n';
  const auto save_gm = [&](const GmState& gm) {
    save_double(out, gm.x);
    gm.normal.save(out);
  };
  for (const ChannelState& ch : channels_) {
    ch.white.save(out);
    save_gm(ch.ar);
    out << ch.gm.size() << ' ';
    for (const GmState& gm : ch.gm) save_gm(gm);
    out << ch.bank.size() << ' ';
    for (const GmState& gm : ch.bank) save_gm(gm);
    ch.rrw.save(out);
    save_double(out, ch.rrw_value);
    out << '\n';
  }
  return out.str();
}

void Simulator::restore_state(const std::string& state) {
  std::istringstream in(state);
  in.imbue(std::locale::classic());
  std::string tag;
  std::uint64_t produced = 0;
  in >> tag >> produced;
  if (!in || tag != kStateTag) throw std::runtime_error("not a simulator state");
  if (produced > config_.samples) {
    throw std::runtime_error("simulator state is at sample " + std::to_string(produced) +
                             ", past the record's " + std::to_string(config_.samples));
  }
  expect_count(in, channels_.size(), "channels");
  // Read into a copy: a state that turns out bad leaves this one as it was.
  std::vector<ChannelState> channels = channels_;
  const auto restore_gm = [&](GmState& gm) {
    gm.x = restore_double(in);
    gm.normal.restore(in);
  };
  for (ChannelState& ch : channels) {
    ch.white.restore(in);
    restore_gm(ch.ar);
    expect_count(in, ch.gm.size(), "bias-instability terms");
    for (GmState& gm : ch.gm) restore_gm(gm);
    expect_count(in, ch.bank.size(), "bias-instability bank terms");
    for (GmState& gm : ch.bank) restore_gm(gm);
    ch.rrw.restore(in);
    ch.rrw_value = restore_double(in);
  }
  if (!in) throw std::runtime_error("simulator state is truncated or damaged");
  in >> std::ws;
  if (!in.eof()) throw std::runtime_error("simulator state has more than the parameters give");
  channels_ = std::move(channels);
  produced_ = produced;
}

}  // namespace mems_sim
