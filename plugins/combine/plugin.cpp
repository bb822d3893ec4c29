// combine: the sum (a + b) or difference (a - b) of two sample-aligned
// streams, e.g. a filtered residual plus the model it was taken from. The
// side that runs ahead is buffered; streams that differ in rate, channels,
// first index or length stop the graph with a message naming both.
#include <algorithm>
#include <cmath>
#include <driftflow/plugin.hpp>
#include <optional>
#include <string>

#include "paired_streams.hpp"

namespace {

using namespace driftflow;

constexpr Input<Samples> kA{"a", 0};
constexpr Input<Samples> kB{"b", 1};
constexpr Output<Samples> kOut{"out"};

int side_of(PortIndex port) { return port == kA ? 0 : 1; }

// The stream metadata of the first batch that arrived (either side): the
// output inherits it, and its time stamps count from it.
struct Meta {
  std::string unit;
  std::string label;
  double sample_rate_hz = 0;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
  std::uint32_t channels = 1;
};

class Combine : public Node {
 public:
  explicit Combine(const Params& p)
      // The choices are listed in the order of combine::Mode.
      : pairs_(p.get_enum<combine::Mode>("mode")), label_(p.get<std::string>("label")) {}

  void on_batch(PortIndex port, const Batch& batch, Context& ctx) override {
    if (!meta_) {
      meta_ = Meta{batch.unit(),
                   label_.empty() ? batch.label() : label_,
                   batch.sample_rate_hz(),
                   batch.first_index(),
                   batch.first_timestamp_ns(),
                   batch.channels()};
    }
    pairs_.push(side_of(port), batch.first_index(), batch.sample_rate_hz(), batch.channels(),
                batch.values());
    flush(ctx);
  }

  void on_input_end(PortIndex port, Context& ctx) override {
    pairs_.end(side_of(port));
    flush(ctx);
  }

  void finish(Context&) override {
    pairs_.end(0);
    pairs_.end(1);
  }

 private:
  void flush(Context& ctx) {
    const std::uint64_t first = pairs_.take(combined_);
    if (combined_.empty()) return;
    // PairedStreams checked both sides share the channel count, so the
    // combined values are whole samples of meta_->channels.
    auto out = ctx.allocate(kOut, combined_.size() / meta_->channels, meta_->channels);
    const double rate = meta_->sample_rate_hz;
    const auto offset = static_cast<double>(first - meta_->first_index);
    out.set_sample_rate_hz(rate);
    out.set_unit(meta_->unit);
    out.set_label(meta_->label);
    out.set_first_index(first);
    out.set_first_timestamp_ns(
        rate > 0 ? meta_->first_timestamp_ns +
                       static_cast<std::int64_t>(std::llround(offset / rate * 1e9))
                 : meta_->first_timestamp_ns);
    std::copy(combined_.begin(), combined_.end(), out.values().begin());
    ctx.emit(kOut, std::move(out));
  }

  combine::PairedStreams pairs_;
  std::string label_;
  std::optional<Meta> meta_;
  std::vector<double> combined_;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "combine";
  info.version = "2.0.0";
  info.summary = "Sum or difference of two sample-aligned streams";
  info.ports = {
      port(kA, "first operand"),
      port(kB, "second operand, same rate, first index, length and unit").unit_like("a"),
      port(kOut, "a + b (sum) or a - b (difference)").unit_of_input("a"),
  };
  info.params = {
      param("mode", ParamType::kString, "sum", "sum: a + b; difference: a - b")
          .one_of({"sum", "difference"}),
      param("label", ParamType::kString, "", "label of the output; empty = the first input's"),
  };
  info.description =
      "Samples are paired by stream index. Whichever input runs ahead is buffered until the "
      "other catches up (memory grows with the lead). An error names both sides when the "
      "sample rates, channel counts, first indices or final lengths differ, or a side is not "
      "contiguous.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<Combine>(p); })
