// centering: removes the mean of a stream, per channel (modes in centering.hpp).
// Mode `all` (the study's) holds every batch until the input ends and says so
// in the log; `first` holds batches until N samples arrived. The removed mean
// is logged and written to centering.json in the output folder.
#include <cmath>
#include <cstdio>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "centering.hpp"
#include "checkpoint.hpp"

namespace {

using driftflow::Batch;
using driftflow::BatchPtr;
using driftflow::Context;

constexpr driftflow::Input<driftflow::Samples> kIn{"in"};
constexpr driftflow::Output<driftflow::Samples> kOut{"out"};

std::string format_values(const std::vector<double>& v, const std::string& unit) {
  std::string out;
  char buf[40];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v[i]);
    out += buf;
  }
  return (v.size() > 1 ? "[" + out + "]" : out) + (unit.empty() ? "" : " " + unit);
}

// The members a checkpoint saves are those of centering::NodeState.
class CenteringNode : public driftflow::Node, private centering::NodeState {
 public:
  explicit CenteringNode(const driftflow::Params& p)
      : mode_(centering::parse_mode(p.get<std::string>("mode"), p.get<std::string>("running"))),
        first_samples_(static_cast<std::uint64_t>(p.get<std::int64_t>("first_samples"))),
        time_constant_s_(p.get<double>("time_constant_s")),
        fixed_(p.optional<std::vector<double>>("value").value_or(std::vector<double>{})),
        report_file_(p.get<std::string>("report_file")) {
    if (mode_ == centering::Mode::kFixed && fixed_.empty()) {
      throw std::runtime_error(
          "mode 'fixed' needs parameter 'value' (one value, or one per channel)");
    }
  }

  void on_batch(driftflow::PortIndex, const Batch& batch, Context& ctx) override {
    if (!center_) start(batch, ctx);
    if (center_->ready()) {
      auto out = ctx.modify(kOut, batch);  // in place when no one else reads the input
      center_->apply(out.values());
      ctx.emit(kOut, std::move(out));
      return;
    }
    center_->observe(batch.values());
    pending_.emplace_back(&batch);     // held, not copied, until the mean is known
    if (center_->ready()) flush(ctx);  // `first`: the N-th sample just arrived
  }

  void on_input_end(driftflow::PortIndex, Context& ctx) override {
    if (!center_) {
      ctx.log("input ended without samples; nothing to center");
      return;
    }
    if (!center_->ready()) {
      if (mode_ == centering::Mode::kFirst) {
        ctx.log("stream ended after " + std::to_string(center_->report().samples_in_mean) +
                " samples, fewer than first_samples = " + std::to_string(first_samples_) +
                "; removing the mean of those");
      }
      center_->finalize();
      flush(ctx);
    }
  }

  void finish(Context& ctx) override {
    if (!center_) return;
    const centering::Report r = center_->report();
    const bool running = mode_ == centering::Mode::kRunningCumulative ||
                         mode_ == centering::Mode::kRunningExponential;
    if (running) {
      ctx.log("running mean at the end " + format_values(r.mean, unit_) + "; average removed " +
              format_values(r.average_removed, unit_) + " over " + std::to_string(r.samples) +
              " samples");
    } else {
      ctx.log("removed mean " + format_values(r.mean, unit_) +
              (mode_ == centering::Mode::kFixed
                   ? std::string(" (fixed)")
                   : " (mean of " + std::to_string(r.samples_in_mean) + " samples)") +
              " from " + std::to_string(r.samples) + " samples");
    }
    if (report_file_.empty()) return;
    nlohmann::json j;
    j["mode"] = centering::to_string(mode_);
    j["channels"] = channels_;
    j["unit"] = unit_;
    j["sample_rate_hz"] = rate_;
    j["samples"] = r.samples;
    if (running) {
      if (mode_ == centering::Mode::kRunningExponential) j["time_constant_s"] = time_constant_s_;
      j["final_running_mean"] = r.mean;
    } else {
      j["samples_in_mean"] = r.samples_in_mean;
      j["mean"] = r.mean;
    }
    j["average_removed"] = r.average_removed;
    driftflow::write_file_atomically(ctx.output_dir() / report_file_, j.dump(2) + "\n");
  }

  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, Context&) override { centering::save(*this, out); }
  void restore(driftflow::StateReader& in, Context& ctx) override {
    centering::restore(*this, in);
    if (center_ && center_->config().mode != mode_) {
      throw std::runtime_error(std::string("the checkpoint was saved in mode '") +
                               centering::to_string(center_->config().mode) + "', this node is '" +
                               centering::to_string(mode_) + "'");
    }
    if (!pending_.empty()) {
      std::uint64_t held = 0;
      for (const BatchPtr& b : pending_) held += b->samples();
      ctx.log("resumed with " + std::to_string(held) + " samples held until their mean is known");
    }
  }

 private:
  void start(const Batch& batch, Context& ctx) {
    channels_ = batch.channels();
    rate_ = batch.sample_rate_hz();
    unit_ = batch.unit();
    centering::Config c;
    c.mode = mode_;
    c.channels = channels_;
    c.first_samples = first_samples_;
    c.time_constant_s = time_constant_s_;
    c.sample_rate_hz = rate_;
    c.fixed_values = fixed_;
    try {
      center_.emplace(std::move(c));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("centering: ") + e.what());
    }
    if (mode_ == centering::Mode::kAll) {
      ctx.log(
          "mode 'all': holding the whole stream until it ends, then removing its mean "
          "(output starts at end of input)");
    } else if (mode_ == centering::Mode::kFirst) {
      ctx.log("mode 'first': holding the first " + std::to_string(first_samples_) +
              " samples until their mean is known");
    }
  }

  void flush(Context& ctx) {
    for (BatchPtr& held : pending_) {
      auto out = ctx.modify(kOut, *held);
      held.reset();
      center_->apply(out.values());
      ctx.emit(kOut, std::move(out));
    }
    pending_.clear();
    pending_.shrink_to_fit();
    restored_pool_.reset();  // the restored batches' memory, all recycled there by now
  }

  centering::Mode mode_;
  std::uint64_t first_samples_;
  double time_constant_s_;
  std::vector<double> fixed_;
  std::string report_file_;
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "centering";
  // The constructor refuses a fixed mode without values.
  info.check_params = driftflow::check_by_constructing<CenteringNode>;
  info.version = "2.0.0";
  info.summary = "Removes the mean per channel: whole record, first N, running, or fixed";
  info.ports = {port(kIn, "samples"),
                port(kOut, "centered samples (same batches)").unit_of_input("in")};
  info.params = {
      param("mode", ParamType::kString, "all",
            "all: mean of the whole record (buffers until end of stream); first: mean of the "
            "first N samples; running: causal running mean; fixed: subtract 'value'")
          .one_of({"all", "first", "running", "fixed"}),
      param("first_samples", ParamType::kInt, "1000", "N for mode 'first'").range(1, {}),
      param("running", ParamType::kString, "exponential",
            "mode 'running': cumulative (mean of samples 0..k) or exponential (time constant)")
          .one_of({"cumulative", "exponential"}),
      param("time_constant_s", ParamType::kDouble, "10",
            "time constant T of the exponential running mean, s; a = 1 - exp(-1/(fs T))")
          .range(1e-12, {}),
      param("value", ParamType::kDoubleList, "",
            "mode 'fixed': value to subtract (one, or one per channel)"),
      param("report_file", ParamType::kString, "centering.json",
            "file in the output folder for the removed mean (empty: none)")
          .writes_file(),
  };
  info.description =
      "Writes report_file (centering.json) with mode, samples, the removed mean per channel "
      "(constant modes) or the final running mean, and the average value removed. Mode 'all' "
      "emits nothing until its input ends.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<CenteringNode>(p); })
