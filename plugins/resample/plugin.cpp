// resample: a time-stamped record (channel 0 = time in seconds, e.g.
// file_source columns "1,7") becomes a uniform stream at sample_rate_hz:
// sample-and-hold repeats are dropped and the real samples are linearly
// interpolated onto the grid. The Batch carries one start time and a
// nominal rate, so uneven time stamps must be resolved here, before any
// node that trusts first_index / sample_rate_hz.
#include <algorithm>
#include <cmath>
#include <driftflow/plugin.hpp>
#include <driftflow/units.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "held_resampler.hpp"

namespace {

using namespace driftflow;

constexpr Input<Samples> kIn{"in"};
constexpr Output<Samples> kOut{"out"};

enum class OnGap { kError, kWarn };  // in the order of the on_gap choices

class Resample : public Node {
 public:
  explicit Resample(const Params& p)
      : rate_(p.get<double>("sample_rate_hz")),
        drop_held_(p.get<bool>("drop_held")),
        max_gap_s_(p.get<double>("max_gap_s")),
        gap_is_error_(p.get_enum<OnGap>("on_gap") == OnGap::kError),
        label_(p.get<std::string>("label")) {}

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    if (batch.channels() < 2) {
      throw std::runtime_error(
          "input 'in' has " + std::to_string(batch.channels()) +
          " channel(s); resample needs channel 0 = time in seconds and at least one value "
          "channel (file_source columns: \"TIME_COLUMN,VALUE_COLUMN\")");
    }
    if (!resampler_) {
      resample::ResampleOptions o;
      o.out_rate_hz = rate_;
      o.value_channels = batch.channels() - 1;
      o.drop_held = drop_held_;
      o.max_gap_s = max_gap_s_;
      o.gap_is_error = gap_is_error_;
      resampler_.emplace(o);
      // Unit and label are fixed for the stream: the first batch's serve all.
      // Channel 0 is time, consumed here: the values keep their own units.
      unit_ = driftflow::without_first_channel(batch.unit());
      if (label_.empty()) label_ = batch.label();
    }
    out_.clear();
    const std::uint64_t first_out = resampler_->samples_out();
    try {
      resampler_->push(batch.values(), batch.first_index(), out_);
    } catch (const resample::ResampleError& e) {
      throw std::runtime_error(std::string("input 'in' ") + e.what());
    }
    if (out_.empty()) return;
    // The resampler decides how many grid points a batch yields, so it
    // fills a reused scratch vector that is copied into the pooled batch.
    const std::uint32_t channels = batch.channels() - 1;
    auto b = ctx.allocate(kOut, out_.size() / channels, channels);
    b.set_sample_rate_hz(rate_);
    b.set_unit(unit_);
    b.set_label(label_);
    b.set_first_index(first_out);
    b.set_first_timestamp_ns(static_cast<std::int64_t>(
        std::llround((resampler_->first_time() + static_cast<double>(first_out) / rate_) * 1e9)));
    std::copy(out_.begin(), out_.end(), b.values().begin());
    ctx.emit(kOut, std::move(b));
  }

  void finish(Context& ctx) override {
    if (!resampler_ || resampler_->samples_out() == 0) {
      throw std::runtime_error("input 'in' gave no samples to resample");
    }
    const auto& r = *resampler_;
    std::ostringstream line;
    line << r.rows() << " rows, " << r.held_rows() << " held repeats dropped ("
         << 100.0 * static_cast<double>(r.held_rows()) / static_cast<double>(r.rows())
         << "%), longest step between real samples " << r.longest_step() << " s, "
         << r.samples_out() << " samples out at " << rate_ << " Hz";
    if (r.gaps() > 0) line << "; warning: " << r.gaps() << " gaps longer than max_gap_s";
    ctx.log(line.str());
  }

 private:
  double rate_;
  bool drop_held_;
  double max_gap_s_;
  bool gap_is_error_;
  std::string label_;
  std::optional<resample::HeldResampler> resampler_;
  std::string unit_;
  std::vector<double> out_;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "resample";
  info.version = "2.0.0";
  info.summary = "Time-stamped record with held repeats -> uniform stream (linear interpolation)";
  info.ports = {
      port(kIn, "channel 0: time in seconds; channels 1..: values"),
      port(kOut, "the value channels on a uniform grid").unit_from_plugin(),
  };
  info.output_unit = [](const Params&, PortIndex,
                        const std::vector<std::optional<std::string>>& inputs) {
    return inputs.empty() || !inputs[0] ? std::optional<std::string>()
                                        : driftflow::without_first_channel(*inputs[0]);
  };
  info.params = {
      param("sample_rate_hz", ParamType::kDouble, "25", "output rate (grid t0 + k / rate)")
          .range(1e-6, 1e9),
      param("drop_held", ParamType::kBool, "true",
            "drop rows whose values all repeat the previous row (sample-and-hold copies)"),
      param("max_gap_s", ParamType::kDouble, "0.25",
            "longest allowed time between real samples; longer is a gap")
          .range(0, {}),
      param("on_gap", ParamType::kString, "error", "a gap is an error, or interpolated across")
          .one_of({"error", "warn"}),
      param("label", ParamType::kString, "", "label of the output; empty = the input's"),
  };
  info.description =
      "A value is dated by the row where it first appears (the RepoIMU IMU stream is "
      "sample-and-held onto the Vicon clock). Interpolation is linear between real samples, "
      "so choose sample_rate_hz near the real sample rate (the RepoIMU accelerometer updates "
      "at ~26 Hz): a much higher rate invents smooth samples and colours the noise. The first "
      "output sample is at the first row's time (first_timestamp_ns), with first_index 0.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<Resample>(p); })
