// pendulum_plot: collects the streams of the pendulum graph and, at the end,
// writes pendulum.svg (raw, model, filtered over time; residual before and
// after filtering). Given the true motion (simulation), it also writes the
// RMS error of the raw and the filtered signal against it.
#include <array>
#include <cmath>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "pendulum_figure.hpp"

namespace {

using namespace driftflow;

constexpr Input<Samples> kRaw{"raw", 0};
constexpr Input<Samples> kModel{"model", 1, kOptional};
constexpr Input<Samples> kFiltered{"filtered", 2, kOptional};
constexpr Input<Samples> kResidual{"residual", 3, kOptional};
constexpr Input<Samples> kResidualFiltered{"residual_filtered", 4, kOptional};
constexpr Input<Samples> kTruth{"truth", 5, kOptional};
// Input names by index, for messages and to find the traces by name.
constexpr std::array<std::string_view, 6> kInputNames = {
    kRaw.name, kModel.name, kFiltered.name, kResidual.name, kResidualFiltered.name, kTruth.name};

struct Trace {
  std::uint64_t first_index = 0;
  std::vector<double> values;
};

class PendulumPlot : public Node {
 public:
  explicit PendulumPlot(const Params& p)
      : file_(p.get<std::string>("report_file")),
        errors_file_(p.get<std::string>("errors_file")),
        title_(p.get<std::string>("title")) {}

  void on_batch(PortIndex index, const Batch& batch, Context&) override {
    const std::string port(kInputNames.at(index));
    if (batch.channels() > 1) {
      throw std::runtime_error("input '" + port + "' has " + std::to_string(batch.channels()) +
                               " channels; pendulum_plot draws one");
    }
    if (rate_ == 0.0) {
      rate_ = batch.sample_rate_hz();
      unit_ = batch.unit();
      index0_ = batch.first_index();
      time0_ = static_cast<double>(batch.first_timestamp_ns()) * 1e-9;
    }
    if (batch.sample_rate_hz() != rate_) {
      throw std::runtime_error("input '" + port + "' is at " +
                               std::to_string(batch.sample_rate_hz()) + " Hz, others at " +
                               std::to_string(rate_) + " Hz");
    }
    auto [it, fresh] = traces_.try_emplace(port);
    Trace& t = it->second;
    if (fresh) t.first_index = batch.first_index();
    if (batch.first_index() != t.first_index + t.values.size()) {
      throw std::runtime_error("input '" + port + "' is not contiguous at sample " +
                               std::to_string(batch.first_index()));
    }
    const auto v = batch.values();
    t.values.insert(t.values.end(), v.begin(), v.end());
  }

  void finish(Context& ctx) override {
    if (traces_.empty()) throw std::runtime_error("no input delivered any samples to plot");
    std::uint64_t base = UINT64_MAX;
    for (const auto& [name, t] : traces_) base = std::min(base, t.first_index);
    pendulum_plot::Traces f;
    f.sample_rate_hz = rate_;
    f.unit = unit_;
    // Stream time of index `base`, from the timestamp of the first batch seen.
    f.start_time_s = time0_ + (static_cast<double>(base) - static_cast<double>(index0_)) / rate_;
    f.raw = aligned("raw", base);
    f.model = aligned("model", base);
    f.filtered = aligned("filtered", base);
    f.residual = aligned("residual", base);
    f.residual_filtered = aligned("residual_filtered", base);
    write_file_atomically(ctx.output_dir() / file_, pendulum_plot::render_figure(f, title_));
    ctx.log("wrote " + result_file_name(ctx.output_dir(), ctx.output_dir() / file_));

    const std::vector<double> truth = aligned("truth", base);
    if (truth.empty() || errors_file_.empty()) return;
    nlohmann::json report = {
        {"reference", "input 'truth' (the noise-free motion)"},
        {"samples", truth.size()},
    };
    for (const char* name : {"raw", "model", "filtered"}) {
      const auto rms = pendulum_plot::rms_error(aligned(name, base), truth);
      if (rms) report[std::string("rms_error_") + name] = *rms;
    }
    if (report.contains("rms_error_raw") && report.contains("rms_error_filtered")) {
      const double raw = report["rms_error_raw"];
      const double filtered = report["rms_error_filtered"];
      report["filtered_over_raw"] = raw > 0 ? filtered / raw : 0.0;
      ctx.log("RMS error against the true motion: raw " + std::to_string(raw) + ", filtered " +
              std::to_string(filtered));
    }
    write_file_atomically(ctx.output_dir() / errors_file_, report.dump(2) + "\n");
  }

 private:
  // The trace on the common index base, NaN where it has no sample.
  std::vector<double> aligned(const std::string& port, std::uint64_t base) const {
    const auto it = traces_.find(port);
    if (it == traces_.end()) return {};
    const Trace& t = it->second;
    std::vector<double> out(t.first_index - base, std::numeric_limits<double>::quiet_NaN());
    out.insert(out.end(), t.values.begin(), t.values.end());
    return out;
  }

  std::string file_;
  std::string errors_file_;
  std::string title_;
  double rate_ = 0.0;
  std::string unit_;
  std::uint64_t index0_ = 0;
  double time0_ = 0.0;
  std::map<std::string, Trace> traces_;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "pendulum_plot";
  info.version = "2.0.0";
  info.summary = "pendulum.svg: raw, model, filtered; residual before/after filtering";
  info.ports = {
      port(kRaw, "the measurement"),
      port(kModel, "the fitted model").unit_like("raw"),
      port(kFiltered, "model + filtered residual").unit_like("raw"),
      port(kResidual, "measurement - model").unit_like("raw"),
      port(kResidualFiltered, "the Kalman-filtered residual").unit_like("raw"),
      port(kTruth, "the true noise-free motion (simulation): enables the error report")
          .unit_like("raw"),
  };
  info.params = {
      param("report_file", ParamType::kString, "pendulum.svg", "SVG file in the output folder")
          .writes_file(),
      param("errors_file", ParamType::kString, "pendulum_errors.json",
            "with 'truth': RMS errors of raw, model and filtered against it")
          .writes_file(),
      param("title", ParamType::kString, "Damped pendulum: measurement, model, filtered",
            "title of the upper panel"),
  };
  info.description =
      "Buffers every input until the end (memory grows with the record). Traces are aligned "
      "by stream index. Rendered with the shared svg_plot writer (libs/svg_plot).";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<PendulumPlot>(p); })
