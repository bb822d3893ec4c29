// pendulum_subtractor: fits the damped-pendulum model to the stream and emits
// the model and the residual (measurement - model), sample-aligned with the
// input. The fit needs its whole window first, so the node buffers until the
// window is complete (or, with window_s = 0, until the input ends) and then
// emits everything buffered, batch for batch as it came in; after that later
// batches pass straight through. With all five parameters fixed nothing is
// buffered. pendulum.json reports the fit (or why it was refused).
#include <cmath>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <optional>
#include <vector>

#include "pendulum_fit.hpp"
#include "pendulum_report.hpp"

namespace {

using namespace driftflow;
using pendulum::kParamCount;
using pendulum::kParamNames;

constexpr Input<Samples> kIn{"in"};
constexpr Output<Samples> kResidual{"residual", 0, kOptional};
constexpr Output<Samples> kModel{"model", 1, kOptional};

// In the order of the parameters' choices.
enum class BeforeWindow { kModel, kOffset };
enum class OnClipping { kError, kWarn };

// A buffered input batch; its values are in samples_.
struct Held {
  std::uint64_t first_index;
  std::int64_t first_timestamp_ns;
  std::size_t count;
};

class PendulumSubtractor : public Node {
 public:
  explicit PendulumSubtractor(const Params& p)
      : window_s_(p.get<double>("window_s")),
        start_s_(p.get<double>("start_s")),
        offset_before_window_(p.get_enum<BeforeWindow>("before_window") == BeforeWindow::kOffset),
        report_name_(p.get<std::string>("report_file")) {
    options_.clipping_is_error = p.get_enum<OnClipping>("on_clipping") == OnClipping::kError;
    options_.min_r_squared = p.get<double>("min_r_squared");
    bool all_fixed = true;
    for (int i = 0; i < kParamCount; ++i) {
      const auto u = static_cast<std::size_t>(i);
      options_.fixed[u] = p.optional<double>(kParamNames[u]);
      if (options_.fixed[u]) {
        params_[u] = *options_.fixed[u];
      } else {
        all_fixed = false;
      }
    }
    fitted_ = all_fixed;
  }

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    if (batch.channels() > 1) {
      throw std::runtime_error("input 'in' has " + std::to_string(batch.channels()) +
                               " channels; pendulum_subtractor fits one channel (select it "
                               "upstream, e.g. file_source columns)");
    }
    if (!(batch.sample_rate_hz() > 0.0)) {
      throw std::runtime_error(
          "input 'in' has no sample rate; the model's time base is "
          "first_index / sample_rate_hz");
    }
    if (!started_) {
      started_ = true;
      sample_rate_hz_ = batch.sample_rate_hz();
      unit_ = batch.unit();
      next_index_ = batch.first_index();
      window_first_ =
          static_cast<std::uint64_t>(std::ceil(start_s_ * batch.sample_rate_hz() - 1e-9));
      window_end_ = window_s_ > 0.0 ? window_first_ + static_cast<std::uint64_t>(std::llround(
                                                          window_s_ * batch.sample_rate_hz()))
                                    : UINT64_MAX;
    }
    if (batch.first_index() != next_index_) {
      throw std::runtime_error("input 'in' is not contiguous: expected sample " +
                               std::to_string(next_index_) + ", got " +
                               std::to_string(batch.first_index()));
    }
    const auto v = batch.values();
    next_index_ += v.size();
    if (fitted_) {
      // The residual overwrites the measurements where they are; the model
      // needs a buffer of its own, also when nobody reads it.
      OutputBatch model = ctx.allocate_like(kModel, batch);
      if (ctx.connected(kResidual)) {
        OutputBatch residual = ctx.modify(kResidual, batch);
        const std::span<const double> x = residual.values();
        emit_outputs(x, std::move(model), std::move(residual), ctx);
      } else {
        emit_outputs(v, std::move(model), OutputBatch(), ctx);
      }
      return;
    }
    samples_.insert(samples_.end(), v.begin(), v.end());
    held_.push_back({batch.first_index(), batch.first_timestamp_ns(), v.size()});
    if (next_index_ >= window_end_) fit_and_release(ctx);
  }

  void finish(Context& ctx) override {
    if (fitted_ && held_.empty() && !report_written_) {
      // All five parameters were given: nothing was fitted, say so.
      nlohmann::json params = nlohmann::json::object();
      for (int i = 0; i < kParamCount; ++i)
        params[kParamNames[static_cast<std::size_t>(i)]] = {
            {"value", params_[static_cast<std::size_t>(i)]}, {"fitted", false}};
      write_report({{"status", "fixed"}, {"parameters", params}}, ctx);
    }
    if (!fitted_) {
      if (!started_) throw std::runtime_error("input 'in' ended without samples; nothing to fit");
      if (window_end_ != UINT64_MAX) {
        extra_warning_ = "the record ended before the fit window of " + std::to_string(window_s_) +
                         " s was complete; fitted what there was";
      }
      fit_and_release(ctx);
    }
  }

 private:
  void fit_and_release(Context& ctx) {
    const std::uint64_t stream_first = held_.front().first_index;
    const std::uint64_t first = std::max(window_first_, stream_first);
    const std::uint64_t end = std::min(window_end_, next_index_);
    if (first >= end) {
      throw std::runtime_error("the fit window (start_s = " + std::to_string(start_s_) +
                               " s) starts after the last sample (" + std::to_string(next_index_) +
                               " samples)");
    }
    const std::span<const double> window(samples_.data() + (first - stream_first), end - first);
    options_.sample_rate_hz = sample_rate_hz_;
    options_.start_time_s = static_cast<double>(first) / sample_rate_hz_;
    pendulum::FitResult fit;
    try {
      fit = pendulum::fit_pendulum(window, options_);
    } catch (const pendulum::FitError& e) {
      write_report({{"status", "refused"},
                    {"reason", e.what()},
                    {"window", {{"start_s", options_.start_time_s}, {"samples", window.size()}}}},
                   ctx);
      throw std::runtime_error(std::string("pendulum fit refused: ") + e.what());
    }
    if (!extra_warning_.empty()) fit.warnings.push_back(extra_warning_);
    params_ = fit.params;
    fitted_ = true;
    nlohmann::json report = pendulum::report_json(fit, unit_);
    report["unit"] = unit_;
    report["status"] = "fitted";
    write_report(report, ctx);
    for (const std::string& w : fit.warnings) ctx.log("warning: " + w);
    ctx.log("fit: x0 " + std::to_string(fit.params[pendulum::kX0]) + ", alpha " +
            std::to_string(fit.params[pendulum::kAlpha]) + " 1/s, omega " +
            std::to_string(fit.params[pendulum::kOmega]) + " rad/s, residual RMS " +
            std::to_string(fit.residual_rms) + " over " + std::to_string(window.size()) +
            " samples");

    std::size_t offset = 0;
    for (const Held& h : held_) {
      OutputBatch model = held_like(kModel, h, ctx);
      OutputBatch residual =
          ctx.connected(kResidual) ? held_like(kResidual, h, ctx) : OutputBatch();
      emit_outputs({samples_.data() + offset, h.count}, std::move(model), std::move(residual), ctx);
      offset += h.count;
    }
    samples_ = {};
    held_ = {};
  }

  // An output batch with the stream's metadata for the buffered batch `h`.
  OutputBatch held_like(const Output<Samples>& port, const Held& h, Context& ctx) const {
    OutputBatch out = ctx.allocate(port, h.count, 1);
    out.set_sample_rate_hz(sample_rate_hz_);
    out.set_unit(unit_);
    out.set_first_index(h.first_index);
    out.set_first_timestamp_ns(h.first_timestamp_ns);
    return out;
  }

  // Fills `model` (shaped like the measurements `x`) and, unless it is empty
  // (nobody reads the residual), `residual` with x - model; `x` may be the
  // residual's own memory, as each x[i] is read before r[i] is written.
  void emit_outputs(std::span<const double> x, OutputBatch model, OutputBatch residual,
                    Context& ctx) {
    const std::uint64_t first_index = model.view().first_index();
    const std::span<double> m = model.values();
    pendulum::evaluate_model(params_, sample_rate_hz_, first_index, m);
    if (offset_before_window_) {
      for (std::size_t i = 0; i < x.size() && first_index + i < window_first_; ++i)
        m[i] = params_[pendulum::kOffset];
    }
    if (residual) {
      const std::span<double> r = residual.values();
      for (std::size_t i = 0; i < x.size(); ++i) r[i] = x[i] - m[i];
      residual.set_label("residual");
      ctx.emit(kResidual, std::move(residual));
    }
    model.set_label("model");
    if (ctx.connected(kModel)) ctx.emit(kModel, std::move(model));
  }

  void write_report(const nlohmann::json& report, Context& ctx) {
    report_written_ = true;
    if (report_name_.empty()) return;
    write_file_atomically(ctx.output_dir() / report_name_, report.dump(2) + "\n");
  }

  double window_s_;
  double start_s_;
  bool offset_before_window_;
  std::string report_name_;
  pendulum::FitOptions options_;
  pendulum::ParamArray params_{};
  bool fitted_ = false;
  bool started_ = false;
  double sample_rate_hz_ = 0;  // the stream's (the engine keeps it constant)
  std::string unit_;
  std::uint64_t next_index_ = 0;
  std::uint64_t window_first_ = 0;
  std::uint64_t window_end_ = UINT64_MAX;
  std::vector<double> samples_;
  std::vector<Held> held_;
  std::string extra_warning_;
  bool report_written_ = false;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "pendulum_subtractor";
  info.version = "2.0.0";
  info.summary = "Fits x0 e^{-alpha t} cos(omega t + phase) + offset; emits model and residual";
  info.ports = {
      port(kIn, "one channel with a damped oscillation"),
      port(kResidual, "measurement minus model, sample-aligned").unit_of_input("in"),
      port(kModel, "the fitted model at every input sample").unit_of_input("in"),
  };
  auto fixed = [](const char* name, const char* what) {
    return param(name, ParamType::kDouble, "",
                 std::string(what) + "; when given it is held fixed, not fitted");
  };
  info.params = {
      param("window_s", ParamType::kDouble, "0",
            "fit window length in seconds from start_s; 0 = up to the end of the record")
          .range(0, {}),
      param("start_s", ParamType::kDouble, "0",
            "fit window start, stream time in seconds (first_index / sample_rate_hz)")
          .range(0, {}),
      fixed("x0", "amplitude at stream time 0"),
      fixed("alpha", "damping, 1/s"),
      fixed("omega", "angular frequency, rad/s"),
      fixed("phase", "phase at stream time 0, rad"),
      fixed("offset", "constant offset, input unit"),
      param("before_window", ParamType::kString, "model",
            "model for samples before start_s: the extrapolated model, or just the offset "
            "(e.g. before a pendulum is released)")
          .one_of({"model", "offset"}),
      param("on_clipping", ParamType::kString, "error",
            "flat runs at the extremes (saturation): refuse, or fit with a warning")
          .one_of({"error", "warn"}),
      param("min_r_squared", ParamType::kDouble, "0.3",
            "refuse a fit whose model explains less of the variance than this")
          .range(0, 1),
      param("report_file", ParamType::kString, "pendulum.json",
            "result file in the output folder; empty = none")
          .writes_file(),
  };
  info.description =
      "Initial estimates as in the study: omega from zero crossings of the mean-removed signal "
      "refined by a DFT peak scan, x0 from the first period's peak, alpha from a log-linear "
      "fit of the half-period peak envelope; then Levenberg-Marquardt over the free "
      "parameters with standard errors s^2 (J'J)^-1. Refuses (error, and pendulum.json with "
      "status 'refused') fewer than two periods, no oscillation (no crossings, or a spectral "
      "peak less than 20x the side bands), clipping, non-convergence and implausible fits. "
      "Latency: outputs start only when the fit window is complete (window_s = 0: at the end "
      "of the input); the whole window is buffered.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<PendulumSubtractor>(p); })
