// mems_sim_source: the MEMS accelerometer / gyroscope simulator as a graph
// source. The model and its parameters are documented in docs/noise_model.md;
// this file only maps parameters to mems_sim::SimConfig and samples to batches.
#include <chrono>
#include <cmath>
#include <driftflow/plugin.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "mems_sim.hpp"

namespace {

using driftflow::Params;

constexpr driftflow::Output<driftflow::Samples> kOut{"out"};

// A band "shortest,longest" of correlation times; the core checks the values.
mems_sim::CorrelationBand band_from(const Params& p, const std::string& name) {
  const auto values = p.get<std::vector<double>>(name);
  if (values.size() != 2) {
    throw std::runtime_error("'" + name + "' needs two values, the shortest and the longest " +
                             "correlation time in s, got " + std::to_string(values.size()));
  }
  return {values[0], values[1]};
}

mems_sim::SimConfig config_from(const Params& p) {
  mems_sim::SimConfig c;
  c.sample_rate_hz = p.get<double>("sample_rate_hz");
  // duration_s has a default, so only an explicit one conflicts with samples.
  const auto samples = p.optional<std::int64_t>("samples");
  if (samples && p.given("duration_s")) {
    throw std::runtime_error("give either 'samples' or 'duration_s', not both");
  }
  if (samples) {
    c.samples = static_cast<std::uint64_t>(*samples);
  } else {
    c.samples =
        static_cast<std::uint64_t>(std::llround(p.get<double>("duration_s") * c.sample_rate_hz));
  }
  c.channels = static_cast<unsigned>(p.get<std::int64_t>("channels"));
  c.seed = static_cast<std::uint64_t>(p.get<std::int64_t>("seed"));
  c.bias = p.get<double>("bias");
  c.white_density = p.get<double>("white_density");

  const auto ar_tau_s = p.optional<double>("ar_tau_s");
  if (p.given("ar_phi") && ar_tau_s) {
    throw std::runtime_error("give either 'ar_phi' or 'ar_tau_s', not both");
  }
  c.ar_drift.sigma = p.get<double>("ar_sigma");
  if (ar_tau_s) {
    c.ar_drift.phi = mems_sim::phi_from_correlation_time(*ar_tau_s, c.sample_rate_hz);
  } else {
    c.ar_drift.phi = p.get<double>("ar_phi");
  }

  // Lists without a default read as empty.
  const auto taus = p.get<std::vector<double>>("bi_tau_s");
  const auto sigmas = p.get<std::vector<double>>("bi_sigma");
  if (taus.size() != sigmas.size()) {
    throw std::runtime_error("'bi_tau_s' has " + std::to_string(taus.size()) +
                             " values but 'bi_sigma' has " + std::to_string(sigmas.size()) +
                             "; give one sigma per correlation time");
  }
  for (std::size_t j = 0; j < taus.size(); ++j) {
    if (!(taus[j] > 0.0)) {
      throw std::runtime_error("'bi_tau_s' item " + std::to_string(j + 1) + " must be > 0");
    }
    c.bias_instability.push_back(
        {mems_sim::phi_from_correlation_time(taus[j], c.sample_rate_hz), sigmas[j]});
  }
  c.bias_instability_coefficient = p.get<double>("bias_instability");
  c.bias_instability_band = band_from(p, "bias_instability_band_s");
  c.rate_random_walk = p.get<double>("rate_random_walk");
  c.rate_ramp = p.get<double>("rate_ramp");
  c.quantization_step = p.get<double>("quantization_step");

  c.gyro_channels = static_cast<unsigned>(p.get<std::int64_t>("gyro_channels"));
  mems_sim::ChannelModel& g = c.gyro;
  g.bias = p.get<double>("gyro_bias");
  g.white_density = p.get<double>("gyro_white_density");
  g.bias_instability_coefficient = p.get<double>("gyro_bias_instability");
  g.bias_instability_band = band_from(p, "gyro_bias_instability_band_s");
  g.rate_random_walk = p.get<double>("gyro_rate_random_walk");
  g.rate_ramp = p.get<double>("gyro_rate_ramp");
  g.quantization_step = p.get<double>("gyro_quantization_step");
  c.pendulum = {p.get<double>("pendulum_x0"), p.get<double>("pendulum_alpha"),
                p.get<double>("pendulum_omega"), p.get<double>("pendulum_phase")};
  try {
    mems_sim::validate(c);
    mems_sim::validate_batch_size(c, static_cast<std::uint64_t>(p.get<std::int64_t>("batch_size")));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad simulator parameters: ") + e.what());
  }
  return c;
}

std::string unit_from(const mems_sim::SimConfig& c, const Params& p) {
  try {
    return mems_sim::stream_unit(c, p.get<std::string>("unit"), p.get<std::string>("gyro_unit"));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad simulator parameters: ") + e.what());
  }
}

// Stream time of sample `index`, ns.
std::int64_t offset_ns(std::uint64_t index, double sample_rate_hz) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(index) / sample_rate_hz * 1e9));
}

class MemsSimSource : public driftflow::Node {
 public:
  explicit MemsSimSource(const Params& p)
      : sim_(config_from(p)),
        batch_size_(static_cast<std::size_t>(p.get<std::int64_t>("batch_size"))),
        unit_(unit_from(sim_.config(), p)),
        label_(p.get<std::string>("label")),
        realtime_(p.get<bool>("realtime")),
        // Paced without a length of its own it stands in for a live sensor,
        // which Ctrl-C ends normally; a record of a given length (or one
        // computed at full speed) stopped short of it is partial.
        live_(realtime_ && !p.given("duration_s") && !p.given("samples")) {}

  bool produce(driftflow::Context& ctx) override {
    if (ctx.stop_requested() || sim_.remaining() == 0) return false;
    const auto& c = sim_.config();
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(batch_size_, sim_.remaining()));
    std::int64_t first_ns = offset_ns(sim_.produced(), c.sample_rate_hz);
    if (realtime_) {
      // As a live sensor: a batch leaves when its last sample is measured,
      // stamped on the host's monotonic clock (as serial_source's host
      // timestamps), so a sink downstream can tell how late it is.
      using Clock = std::chrono::steady_clock;
      // The clock of sample 0. After a restore it is set so that the next
      // sample is due now: pacing goes on from the resume, without rushing
      // to catch up with the time the run was down.
      if (!start_) {
        start_ =
            Clock::now() - std::chrono::nanoseconds(offset_ns(sim_.produced(), c.sample_rate_hz));
      }
      const auto due =
          *start_ + std::chrono::nanoseconds(offset_ns(sim_.produced() + n - 1, c.sample_rate_hz));
      while (Clock::now() < due) {
        if (ctx.stop_requested()) return false;
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
      }
      first_ns +=
          std::chrono::duration_cast<std::chrono::nanoseconds>(start_->time_since_epoch()).count();
    }
    driftflow::OutputBatch batch = ctx.allocate(kOut, n, c.total_channels());
    batch.set_sample_rate_hz(c.sample_rate_hz);
    batch.set_first_index(sim_.produced());
    batch.set_first_timestamp_ns(first_ns);
    batch.set_unit(unit_);
    batch.set_label(label_);
    // The simulator writes every value of the pooled buffer, so it needs no clearing.
    sim_.generate(batch.values(), n);
    ctx.emit(kOut, std::move(batch));
    return sim_.remaining() > 0;
  }

  // The simulator's position and generator states are all there is: the
  // pacing clock is set afresh on the first paced batch after a restore.
  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, driftflow::Context&) override {
    out.text(sim_.save_state());
  }
  void restore(driftflow::StateReader& in, driftflow::Context&) override {
    sim_.restore_state(in.text());
  }

  void finish(driftflow::Context& ctx) override {
    // Stopped short of the record's length: the results cover part of it
    // and say so.
    if (sim_.remaining() == 0 || live_) return;
    const std::string stopped = "simulation stopped after " + std::to_string(sim_.produced()) +
                                " of " + std::to_string(sim_.config().samples) + " samples";
    ctx.log(stopped + " (stop requested)");
    ctx.mark_partial(stopped);
  }

 private:
  mems_sim::Simulator sim_;
  std::size_t batch_size_;
  std::string unit_;
  std::string label_;
  bool realtime_;
  bool live_;
  std::optional<std::chrono::steady_clock::time_point> start_;
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "mems_sim_source";
  info.version = "2.1.0";
  info.summary =
      "Seedable 6-axis MEMS IMU simulator: accelerometer and gyroscope channels (white, AR(1), "
      "Gauss-Markov, bias instability, RRW, rate ramp, quantization, optional damped pendulum)";
  info.ports = {port(kOut, "simulated samples, interleaved by channel").unit_from_plugin()};
  info.params = {
      param("sample_rate_hz", ParamType::kDouble, "100", "sample rate fs, Hz").range(1e-6, 1e9),
      param("duration_s", ParamType::kDouble, "120",
            "record length in seconds (samples = round(duration_s * fs))")
          .range(0, 1e9),
      param("samples", ParamType::kInt, "", "record length in samples (instead of duration_s)")
          .range(0, 1e12),
      param("channels", ParamType::kInt, "1",
            "independent accelerometer channels with the same model (channels 0 .. channels-1)")
          .range(1, 4096),
      param("gyro_channels", ParamType::kInt, "0",
            "gyroscope channels after the accelerometer channels, each with the gyro_* model; "
            "adding them leaves the accelerometer samples unchanged")
          .range(0, 64),
      param("seed", ParamType::kInt, "1",
            "seed; the same seed gives the same samples on every machine")
          .range(0, 9.2e18),
      param("bias", ParamType::kDouble, "0", "constant offset, e.g. -9.80665 for -1 g"),
      param("white_density", ParamType::kDouble, "0",
            "white noise density N, unit/sqrt(Hz); per-sample std N*sqrt(fs); ADEV N/sqrt(tau)")
          .range(0, {}),
      param("ar_phi", ParamType::kDouble, "0", "AR(1) drift coefficient phi")
          .range(-0.999999, 0.999999),
      param("ar_tau_s", ParamType::kDouble, "",
            "AR(1) drift correlation time T instead of ar_phi: phi = exp(-1/(fs*T))")
          .range(1e-12, {}),
      param("ar_sigma", ParamType::kDouble, "0",
            "AR(1) drift stationary std (0 = off); innovation std sigma*sqrt(1-phi^2)")
          .range(0, {}),
      param("bi_tau_s", ParamType::kDoubleList, "",
            "bias instability: correlation times of a sum of Gauss-Markov terms, s")
          .range(1e-12, {}),
      param("bi_sigma", ParamType::kDoubleList, "",
            "bias instability: stationary std of each Gauss-Markov term (same count)")
          .range(0, {}),
      param("bias_instability", ParamType::kDouble, "0",
            "bias instability coefficient B, unit (0 = off): a bank of Gauss-Markov terms over "
            "bias_instability_band_s whose ADEV floor is 0.664 B (AVAR B^2 2 ln2/pi)")
          .range(0, {}),
      param("bias_instability_band_s", ParamType::kDoubleList, "0.1,1000",
            "shortest,longest correlation time of the bias_instability bank, s (log-spaced, 2 "
            "per octave, at most 64 terms); the floor holds well inside the band")
          .range(1e-12, {}),
      param("rate_random_walk", ParamType::kDouble, "0",
            "rate random walk K, unit/s/sqrt(Hz); ADEV K*sqrt(tau/3)")
          .range(0, {}),
      param("rate_ramp", ParamType::kDouble, "0",
            "rate ramp R, unit/s: adds R*t (t = k/fs); ADEV R*tau/sqrt(2)"),
      param("quantization_step", ParamType::kDouble, "0",
            "round each output to this step (0 = off); adds ~step^2/12 white variance")
          .range(0, {}),
      param("pendulum_x0", ParamType::kDouble, "0",
            "damped pendulum amplitude x0 (0 = off): + x0 e^{-alpha t} cos(omega t + phase)"),
      param("pendulum_alpha", ParamType::kDouble, "0", "pendulum damping alpha, 1/s").range(0, {}),
      param("pendulum_omega", ParamType::kDouble, "0", "pendulum angular frequency, rad/s"),
      param("pendulum_phase", ParamType::kDouble, "0", "pendulum phase, rad"),
      param("gyro_bias", ParamType::kDouble, "0", "gyro channels: constant offset, gyro_unit"),
      param("gyro_white_density", ParamType::kDouble, "0",
            "gyro channels: angle random walk N, gyro_unit/sqrt(Hz); ADEV N/sqrt(tau)")
          .range(0, {}),
      param("gyro_bias_instability", ParamType::kDouble, "0",
            "gyro channels: bias instability coefficient B, gyro_unit; ADEV floor 0.664 B")
          .range(0, {}),
      param("gyro_bias_instability_band_s", ParamType::kDoubleList, "0.1,1000",
            "gyro channels: shortest,longest correlation time of the bias instability bank, s")
          .range(1e-12, {}),
      param("gyro_rate_random_walk", ParamType::kDouble, "0",
            "gyro channels: rate random walk K, gyro_unit/s/sqrt(Hz); ADEV K*sqrt(tau/3)")
          .range(0, {}),
      param("gyro_rate_ramp", ParamType::kDouble, "0",
            "gyro channels: rate ramp R, gyro_unit/s; ADEV R*tau/sqrt(2)"),
      param("gyro_quantization_step", ParamType::kDouble, "0",
            "gyro channels: round each output to this step (0 = off)")
          .range(0, {}),
      param("batch_size", ParamType::kInt, "100",
            "samples per emitted batch; batch_size x (channels + gyro_channels) at most 2^26")
          .range(1, 1e7),
      param("unit", ParamType::kString, "m/s^2",
            "unit of the accelerometer channels written into the batches"),
      param("gyro_unit", ParamType::kString, "rad/s",
            "unit of the gyro channels; with gyro_channels > 0 the batches' unit is the "
            "comma-separated list of per-channel units"),
      param("label", ParamType::kString, "", "stream label written into the batches"),
      param("realtime", ParamType::kBool, "false",
            "pace the output at sample_rate_hz as a live sensor: each batch leaves when its last "
            "sample is due, timestamps on the host's monotonic clock (default: as fast as the "
            "graph takes them, timestamps from 0)"),
  };
  info.description =
      "Every term of every channel draws from its own std::mt19937_64 engine (seeded from "
      "seed, channel and term with splitmix64) through a Marsaglia polar normal generator "
      "written with IEEE-exact operations, so records are bit-identical across machines and "
      "independent of batch_size. Gyro channel j is seeded as channel channels + j, so adding "
      "gyro channels leaves the accelerometer channels unchanged. Without gyro channels the "
      "batches' unit is `unit`; with them it is one unit per channel joined with commas (e.g. "
      "m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s), which allan_sink reads as per-channel units. The "
      "pendulum moves the accelerometer channels only. The full model and the Allan signature "
      "of each term: docs/noise_model.md.";
  // The same checks as creating the node, so that `validate` refuses them.
  info.output_unit = [](const Params& p, PortIndex,
                        const std::vector<std::optional<std::string>>&) {
    return std::optional<std::string>(unit_from(config_from(p), p));
  };
  info.check_params = [](const Params& p) -> std::string {
    config_from(p);
    return {};
  };
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<MemsSimSource>(p); })
