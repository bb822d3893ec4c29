// model_identifier: collects a window of one channel (the whole record by
// default, or N samples, tumbling or sliding), runs the study's
// identification (ADF n/c/ct, ACF/PACF, ARMA order search by AIC/BIC, LS
// AR(1), Ljung-Box), writes identify.json and emits a ModelUpdate, and
// passes every sample through unchanged.
//
// Ordering promise: a batch is forwarded on `out` only once every sample in
// it belongs to a window that has been identified, so a downstream
// ar_kalman receives the model before the samples it was fitted on. In
// whole-record mode the record is buffered and forwarded after the model.
//
// Checkpoints save everything the node holds between messages
// (identifier_state.hpp).
#include <algorithm>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <driftflow/units.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "identifier_state.hpp"
#include "identify.hpp"
#include "identify_json.hpp"

namespace {

using namespace model_identifier;

constexpr driftflow::Input<driftflow::Samples> kIn{"in"};
constexpr driftflow::Output<driftflow::Samples> kOut{"out"};
constexpr driftflow::Output<driftflow::Model> kModel{"model", 1, driftflow::kOptional};

// The unit of each kind of number in identify.json: levels in the stream's
// unit U, variances in U^2, everything else (coefficients, test statistics,
// log-likelihoods, information criteria) without one.
nlohmann::json value_units(const std::string& unit) {
  const std::string u = unit.empty() ? "U" : unit;
  const std::string squared = unit.empty() ? "U^2" : "(" + unit + ")^2";
  return {{"mean", u},
          {"best.constant", u},
          {"best.sigma2", squared},
          {"noise_split.process_variance", squared},
          {"noise_split.measurement_variance", squared},
          {"other", "dimensionless"},
          {"U", unit.empty() ? "the stream declares no unit" : unit}};
}

// In the order of window_mode's choices.
enum class WindowMode { kTumbling, kSliding };

// Criterion, AdfAutolag and PacfMethod list their values in the order of
// the parameters' choices, so get_enum maps the strings directly.
model_identifier::IdentifyOptions options_from(const driftflow::Params& p) {
  IdentifyOptions o;
  o.max_p = static_cast<int>(p.get<std::int64_t>("max_p"));
  o.max_q = static_cast<int>(p.get<std::int64_t>("max_q"));
  o.criterion = p.get_enum<Criterion>("criterion");
  o.center = p.get<bool>("center");
  o.adf_autolag = p.get_enum<AdfAutolag>("adf_autolag");
  o.adf_maxlag = static_cast<int>(p.get<std::int64_t>("adf_maxlag"));
  o.acf_lags = static_cast<int>(p.get<std::int64_t>("acf_lags"));
  o.pacf_method = p.get_enum<PacfMethod>("pacf_method");
  o.restarts = p.get<bool>("restarts");
  return o;
}

WindowPlan plan_from(const driftflow::Params& p) {
  WindowPlan plan;
  plan.window = static_cast<std::size_t>(p.get<std::int64_t>("window"));
  plan.sliding = p.get_enum<WindowMode>("window_mode") == WindowMode::kSliding;
  plan.hop = static_cast<std::size_t>(p.get<std::int64_t>("hop"));
  if (plan.hop == 0) plan.hop = plan.window / 2 == 0 ? 1 : plan.window / 2;
  return plan;
}

class ModelIdentifier : public driftflow::Node {
 public:
  explicit ModelIdentifier(const driftflow::Params& p)
      : options_(options_from(p)),
        window_(plan_from(p).window),
        channel_(static_cast<std::uint32_t>(p.get<std::int64_t>("channel"))),
        file_(p.get<std::string>("report_file")),
        reference_ar1_(p.optional<double>("reference_ar1")),
        reference_source_(p.get<std::string>("reference_source")),
        abandon_on_stop_(p.get<std::string>("on_stop") == "abandon"),
        state_(plan_from(p), channel_) {
    if (window_ != 0 && window_ < minimum_samples(options_.max_p, options_.max_q)) {
      throw std::runtime_error("parameter window: " + std::to_string(window_) +
                               " samples is fewer than ARMA(" + std::to_string(options_.max_p) +
                               "," + std::to_string(options_.max_q) + ") candidates need (" +
                               std::to_string(minimum_samples(options_.max_p, options_.max_q)) +
                               ")");
    }
  }

  void on_batch(driftflow::PortIndex, const driftflow::Batch& batch,
                driftflow::Context& ctx) override {
    const std::uint32_t channels = batch.channels();
    if (channel_ >= channels) {
      throw std::runtime_error("parameter channel: " + std::to_string(channel_) +
                               " but the stream has " + std::to_string(channels) + " channel(s)");
    }
    state_.append(batch);
    if (window_ == 0) return;  // whole record: everything happens in finish()
    // Identify every complete window (tumbling: disjoint; sliding: every hop).
    while (const auto begin = state_.next_window()) {
      identify_window(*begin, ctx);
      state_.window_done(*begin);
    }
    forward_released(ctx);
  }

  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, driftflow::Context&) override { state_.save(out); }
  void restore(driftflow::StateReader& in, driftflow::Context& ctx) override {
    state_.restore(in);
    // A window a stop abandoned before the checkpoint stays without a
    // result: the resumed run's results cover less than its input too.
    for (const auto& why : state_.abandoned()) ctx.mark_partial(why);
  }

  void finish(driftflow::Context& ctx) override {
    if (window_ == 0) {
      if (state_.samples_seen() == 0) throw std::runtime_error("no samples arrived on input 'in'");
      identify_window(0, ctx);
    } else if (state_.windows_done() == 0) {
      ctx.log("record of " + std::to_string(state_.samples_seen()) +
              " samples is shorter than window " + std::to_string(window_) +
              ": no model identified");
    }
    state_.release_all();
    forward_released(ctx);
    if (!state_.results().empty()) {
      nlohmann::json out = state_.results().back();
      if (window_ != 0) out["windows"] = state_.results();
      // A published value to compare with travels in the result file, so the
      // reader (driftflow report) prints what the graph declared.
      if (reference_ar1_) {
        out["study_reference"] = {{"quantity", "ar1_ls"},
                                  {"value", *reference_ar1_},
                                  {"unit", ""},
                                  {"source", reference_source_}};
      }
      driftflow::write_file_atomically(ctx.output_dir() / file_, out.dump(1) + "\n");
    }
  }

 private:
  void identify_window(std::size_t begin, driftflow::Context& ctx) {
    const std::size_t count = window_ == 0 ? state_.samples_seen() : window_;
    const std::span<const double> x = state_.values(begin, count);
    const std::uint64_t first_index = state_.first_index();
    Identification id;
    IdentifyOptions options = options_;
    if (abandon_on_stop_) options.stop = [&ctx] { return ctx.stop_requested(); };
    try {
      id = identify(x, options);
    } catch (const FitStopped&) {
      // Ctrl-C while the grid is fitted: no model rather than a wait of
      // seconds (or minutes for a large grid); the log says so.
      const std::string stopped = "stop requested during the ARMA fits of the window of samples " +
                                  std::to_string(first_index + begin) + ".." +
                                  std::to_string(first_index + begin + count - 1) +
                                  ": no model identified";
      ctx.log(stopped);
      ctx.mark_partial(stopped);
      state_.add_abandoned(stopped);
      return;
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string(e.what()) + " (window of samples " +
                               std::to_string(first_index + begin) + ".." +
                               std::to_string(first_index + begin + count - 1) + ")");
    }
    nlohmann::json j = to_json(id);
    j["window"] = {{"first_index", first_index + begin}, {"samples", count}};
    // Of the channel identified, which the numbers belong to.
    const std::string unit = driftflow::channel_unit(state_.unit(), channel_);
    j["unit"] = unit;
    j["units"] = value_units(unit);
    state_.add_result(std::move(j));
    const ArmaFit& best = id.candidates[id.best];
    if (ctx.connected(kModel)) {
      driftflow::msg::ModelUpdate m;
      for (double a : best.ar) m.add_ar(a);
      for (double t : best.ma) m.add_ma(t);
      m.set_constant(best.mean);
      m.set_innovation_variance(best.sigma2);
      // Only a split the record supports says something about q and r;
      // otherwise both stay 0 ("not known") and ar_kalman estimates them.
      if (id.noise.identifiable &&
          (id.noise.source == "arma11" || id.noise.source == "ar_noise_ml")) {
        m.set_process_variance(id.noise.process_variance);
        m.set_measurement_variance(id.noise.measurement_variance);
        for (double a : id.noise.state_ar) m.add_state_ar(a);
      }
      m.set_mean(id.mean);
      m.set_aic(best.aic);
      m.set_bic(best.bic);
      m.set_window_first_index(first_index + begin);
      m.set_window_samples(count);
      ctx.emit(kModel, m);
    }
    char line[200];
    std::snprintf(line, sizeof line, "window %zu samples: best ARMA(%d,%d) trend %s, AIC %.3f",
                  count, best.p, best.q, best.constant ? "c" : "n", best.aic);
    ctx.log(line);
    for (const std::string& note : id.notes) ctx.log(note);
  }

  void forward_released(driftflow::Context& ctx) {
    const bool connected = ctx.connected(kOut);
    state_.pop_released([&](const HeldBatch& held) {
      if (connected) send(held, ctx);
    });
  }

  // A batch as received goes on without a copy; one a checkpoint restored
  // goes as a new batch equal to it, so that the stream is the same.
  static void send(const HeldBatch& held, driftflow::Context& ctx) {
    if (const driftflow::Batch* b = held.received()) {
      ctx.forward(kOut, *b);
      return;
    }
    const BatchCopy& c = held.saved();
    driftflow::OutputBatch out = ctx.allocate(kOut, c.samples(), c.channels);
    std::copy(c.values.begin(), c.values.end(), out.values().begin());
    out.set_first_index(c.first_index);
    out.set_first_timestamp_ns(c.first_timestamp_ns);
    out.set_sample_rate_hz(c.sample_rate_hz);
    out.set_unit(c.unit);
    out.set_label(c.label);
    ctx.emit(kOut, std::move(out));
  }

  IdentifyOptions options_;
  std::size_t window_;
  std::uint32_t channel_;
  std::string file_;
  std::optional<double> reference_ar1_;
  std::string reference_source_;
  // A stop request (Ctrl-C) ends a live capture, and its record is then
  // identified as a whole ("finish"); where the record is a file the user
  // no longer wants analysed (driftflow identify), it abandons the fits.
  bool abandon_on_stop_;
  IdentifierState state_;  // everything that changes as batches arrive
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "model_identifier";
  // The constructor refuses the window against the orders.
  info.check_params = driftflow::check_by_constructing<ModelIdentifier>;
  info.version = "2.0.0";
  info.summary =
      "ADF (n/c/ct), ACF/PACF and ARMA(p,q) order selection by exact MLE, as statsmodels";
  info.ports = {port(kIn, "samples to identify"),
                port(kOut, "the input samples, unchanged, after the model").unit_of_input("in"),
                port(kModel, "identified model per window").unit_from_plugin()};
  // The model belongs to the one channel identified: its q and r are in
  // that channel's unit squared.
  info.output_unit = [](const driftflow::Params& p, driftflow::PortIndex,
                        const std::vector<std::optional<std::string>>& inputs) {
    if (inputs.empty() || !inputs[0]) return std::optional<std::string>();
    return std::optional<std::string>(driftflow::channel_unit(
        *inputs[0], static_cast<std::size_t>(p.get<std::int64_t>("channel"))));
  };
  info.params = {
      param("max_p", ParamType::kInt, "3", "largest AR order tried").range(0, 8),
      param("max_q", ParamType::kInt, "3", "largest MA order tried").range(0, 8),
      param("criterion", ParamType::kString, "aic", "order selection criterion")
          .one_of({"aic", "bic"}),
      param("window", ParamType::kInt, "0", "samples per window; 0 = the whole record")
          .range(0, {}),
      param("window_mode", ParamType::kString, "tumbling", "windows disjoint or overlapping")
          .one_of({"tumbling", "sliding"}),
      param("hop", ParamType::kInt, "0", "sliding windows start every hop samples; 0 = window/2")
          .range(0, {}),
      param("adf_autolag", ParamType::kString, "aic", "ADF lag selection (none = adf_maxlag)")
          .one_of({"aic", "bic", "t-stat", "none"}),
      // Lags and the channel are held as int / uint32: bounded so that no
      // value in range wraps when narrowed.
      param("adf_maxlag", ParamType::kInt, "-1", "largest ADF lag; -1 = 12 (n/100)^(1/4)")
          .range(-1, 1e6),
      param("acf_lags", ParamType::kInt, "40", "ACF/PACF lags (at most n/2 - 1)").range(1, 1e6),
      param("pacf_method", ParamType::kString, "yw",
            "yw: Yule-Walker, adjusted autocovariances (statsmodels default); ywm: biased; ols")
          .one_of({"yw", "ywm", "ols"}),
      param("center", ParamType::kBool, "false", "remove the window mean before the analysis"),
      param("restarts", ParamType::kBool, "true",
            "restart the ARMA searches whose optimum has nearly cancelling roots or a root "
            "near the unit circle: higher maxima on some candidates, up to twice the time"),
      param("on_stop", ParamType::kString, "finish",
            "on a stop request (Ctrl-C): finish identifies what arrived (the end of a live "
            "capture); abandon gives up the fits at once, without a result")
          .one_of({"finish", "abandon"}),
      param("channel", ParamType::kInt, "0", "0-based channel of a multi-channel stream")
          .range(0, 65535),
      param("report_file", ParamType::kString, "identify.json", "result file in the output folder")
          .writes_file(),
      param("reference_ar1", ParamType::kDouble, "",
            "published least-squares AR(1) coefficient to compare ar1_ls with; written to "
            "identify.json as study_reference")
          .range(-1, 1),
      param("reference_source", ParamType::kString, "",
            "where reference_ar1 comes from (publication, sensor, record)"),
  };
  info.description =
      "Writes identify.json: n, mean, adf[] (statistic, pvalue (MacKinnon 1994), usedlag, nobs,\n"
      "critical 1/5/10% (MacKinnon 2010)), acf, pacf, band (1.96/sqrt(n)), candidates[] (p, q,\n"
      "trend, llf, aic, bic, params in statsmodels order [const] ar.. ma.. sigma2, converged,\n"
      "at_unit_circle (stopped at a root on the unit circle: a supremum, not a maximum),\n"
      "gradient_norm (infinity norm, -llf/n over the unconstrained parameters), starts_tried,\n"
      "start_won (statsmodels start, zeros, warm from a neighbouring order or the other trend)),\n"
      "best, ar1_ls, ljung_box, noise_split; with window > 0 also windows[] (one per window).\n"
      "ModelUpdate: ar, ma, constant (= the ARMA mean mu, statsmodels' const), innovation\n"
      "variance, and q/r for ar_kalman from the ARMA(1,1) candidate read as AR(1) + white\n"
      "measurement noise: r = -sigma2 theta / phi, q = sigma2 (1 + theta^2) - r (1 + phi^2);\n"
      "when that has no non-negative solution, q = sigma2 of the best model and r = 0.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<ModelIdentifier>(p); })
