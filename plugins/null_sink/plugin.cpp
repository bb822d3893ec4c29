// null_sink: counts and discards samples; prints the count and the rate at
// end of stream. The cheapest possible consumer, for measuring a graph;
// with `latency`, also how late samples arrive (latency_recorder.hpp).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "latency_recorder.hpp"

namespace {

constexpr driftflow::Input<driftflow::Samples> kIn{"in"};

class NullSink : public driftflow::Node {
 public:
  explicit NullSink(const driftflow::Params& params)
      : quiet_(params.get<bool>("quiet")),
        latency_(params.get<bool>("latency")),
        warmup_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(params.get<double>("latency_warmup_s")))) {}

  void on_batch(driftflow::PortIndex, const driftflow::Batch& batch, driftflow::Context&) override {
    const auto now = std::chrono::steady_clock::now();
    // After a restore, the time counted before the checkpoint carries on
    // (the warm-up and the rate cover the time spent running, not the
    // time the run was down).
    if (!started_) {
      started_ = now - resumed_elapsed_.value_or(std::chrono::steady_clock::duration{});
    }
    const std::uint64_t n = batch.samples();
    samples_ += n;
    if (latency_ && n > 0 && now - *started_ >= warmup_) {
      recorder_.add(
          batch.first_timestamp_ns(), n, batch.sample_rate_hz(),
          std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
    }
  }

  void finish(driftflow::Context& ctx) override {
    if (latency_) report_latency(ctx);
    if (quiet_) return;
    const double seconds = std::chrono::duration<double>(running()).count();
    char line[160];
    std::snprintf(line, sizeof line, "%llu samples in %.3f s (%.4g samples/s)",
                  static_cast<unsigned long long>(samples_), seconds,
                  seconds > 0 ? static_cast<double>(samples_) / seconds : 0.0);
    ctx.log(line);
  }

  // The count, the running time so far and the latencies measured: the
  // latencies of the batches still to come are measured live after the
  // restore, as they would have been.
  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, driftflow::Context&) override {
    out.value<std::uint64_t>(samples_);
    out.flag(started_.has_value());
    out.value<std::int64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(running()).count());
    out.values(recorder_.latencies_us());
    out.value<std::uint64_t>(recorder_.skipped());
    out.value<std::uint64_t>(recorder_.rejected());
  }
  void restore(driftflow::StateReader& in, driftflow::Context&) override {
    samples_ = in.value<std::uint64_t>();
    const bool started = in.flag("the started flag");
    const std::chrono::nanoseconds elapsed(in.value<std::int64_t>());
    if (started) {
      resumed_elapsed_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(elapsed);
    }
    auto latencies = in.values<double>();
    const auto skipped = in.value<std::uint64_t>();
    const auto rejected = in.value<std::uint64_t>();
    recorder_.restore(std::move(latencies), static_cast<std::size_t>(skipped),
                      static_cast<std::size_t>(rejected));
  }

 private:
  // Time since the first batch (before a restore: since the first batch
  // of the run that took the checkpoint, its downtime left out).
  std::chrono::steady_clock::duration running() const {
    if (started_) return std::chrono::steady_clock::now() - *started_;
    return resumed_elapsed_.value_or(std::chrono::steady_clock::duration{});
  }

  // <out>/<node>_latency.json, and one line in the log.
  void report_latency(driftflow::Context& ctx) {
    const auto summary = recorder_.summary();
    if (recorder_.rejected() > 0) {
      ctx.log("latency: " + std::to_string(recorder_.rejected()) +
              " batches had timestamps not on this host's monotonic clock (a file or a remote "
              "host's clock?) and were not measured");
    }
    if (!summary) return;
    char line[200];
    std::snprintf(line, sizeof line,
                  "latency of %zu batches (arrival - last sample's timestamp): p50 %.1f us, "
                  "p99 %.1f us, max %.1f us",
                  summary->batches, summary->p50_us, summary->p99_us, summary->max_us);
    ctx.log(line);
    const nlohmann::ordered_json json = {{"node", ctx.node_name()},
                                         {"clock", "host monotonic"},
                                         {"batches", summary->batches},
                                         {"not_measured_beyond_capacity", recorder_.skipped()},
                                         {"not_on_this_clock", recorder_.rejected()},
                                         {"p50_us", summary->p50_us},
                                         {"p99_us", summary->p99_us},
                                         {"max_us", summary->max_us},
                                         {"mean_us", summary->mean_us}};
    driftflow::write_file_atomically(ctx.output_dir() / (ctx.node_name() + "_latency.json"),
                                     json.dump(2) + "\n");
  }

  bool quiet_;
  bool latency_;
  std::chrono::steady_clock::duration warmup_;
  std::uint64_t samples_ = 0;
  std::optional<std::chrono::steady_clock::time_point> started_;
  // Restored: the time since the first batch at the checkpoint.
  std::optional<std::chrono::steady_clock::duration> resumed_elapsed_;
  null_sink::LatencyRecorder recorder_;
};

std::vector<driftflow::FileWritten> files_written(const driftflow::Params& p) {
  if (!p.get<bool>("latency")) return {};
  return {{p.node_name() + "_latency.json", "latency: true, its <node name>_latency.json"}};
}

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "null_sink";
  info.version = "2.0.0";
  info.summary = "Counts and discards samples; prints samples and samples/s at the end";
  info.ports = {port(kIn, "samples to count")};
  info.params = {
      param("quiet", ParamType::kBool, "false", "print nothing at the end"),
      param("latency", ParamType::kBool, "false",
            "measure how late batches arrive (arrival minus the last sample's timestamp, host "
            "monotonic clock: live sources on this host); writes <out>/<node>_latency.json "
            "with p50/p99/max"),
      param("latency_warmup_s", ParamType::kDouble, "0",
            "with latency: do not measure batches that arrive within this many seconds of the "
            "first (connection set-up and start-up backlog)")
          .range(0, 1e6)};  // in nanoseconds it must fit the clock's 64 bits
  info.files_written = files_written;
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<NullSink>(p); })
