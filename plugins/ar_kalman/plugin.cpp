// ar_kalman: the AR(p) Kalman filter of kalman_filter.hpp as a graph node, one
// filter per channel.
//
// Where the model comes from, for each of phi, q, r (first that applies):
//   1. the latest ModelUpdate on the optional `model` input (q, r only if > 0),
//      read as model_reading.hpp says: every ARMA(p, q) model_identifier can
//      send is accepted (AR(0): a white state; MA terms: the AR part, noted),
//   2. the parameter,
//   3. an estimate from the data (ar_model.hpp: autocovariance method) over
//      the first `estimate_samples` samples (0 = the whole stream); for an
//      AR(0) model without q and r: q = the model's innovation variance,
//      r = 0 (white data cannot separate them; said in the log and report).
// Samples wait (are buffered) while a connected `model` input has not
// delivered its first model, or while an estimate still needs data. Later
// models update the running filters (a new order makes new filters). A
// white record never stops the graph: what cannot be identified is said.
// Everything used is logged and written to kalman.json.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <driftflow/live_figures.hpp>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ar_model.hpp"
#include "filter_state.hpp"
#include "kalman_filter.hpp"
#include "kalman_report.hpp"
#include "model_reading.hpp"

namespace {

using driftflow::Batch;
using driftflow::BatchPtr;
using driftflow::Context;
using driftflow::msg::ModelUpdate;
namespace ak = ar_kalman;
using ak::fmt;
using ak::fmt_list;

constexpr driftflow::Input<driftflow::Samples> kIn{"in"};
constexpr driftflow::Input<driftflow::Model> kModel{"model", 1, driftflow::kOptional};
constexpr driftflow::Output<driftflow::Samples> kOut{"out"};
constexpr driftflow::Output<driftflow::Samples> kInnovation{"innovation", 1, driftflow::kOptional};

constexpr const char* kWhiteStateNote =
    "AR(0) (white state): q and r are not identifiable from white data (only q + r is); "
    "using q = the model's innovation variance and r = 0, so the filter passes z through; "
    "give q and r to choose the constant gain q / (q + r)";

// The members a checkpoint saves are those of ar_kalman::NodeState.
class ArKalmanNode : public driftflow::Node, private ak::NodeState {
 public:
  explicit ArKalmanNode(const driftflow::Params& p)
      : param_phi_(p.optional<std::vector<double>>("phi").value_or(std::vector<double>{})),
        param_q_(p.optional<double>("q")),
        param_r_(p.optional<double>("r")),
        estimate_samples_(static_cast<std::size_t>(p.get<std::int64_t>("estimate_samples"))),
        report_file_(p.get<std::string>("report_file")) {
    // The choices are listed in the order of the enums.
    options_.covariance = p.get_enum<ak::Covariance>("covariance");
    options_.gain = p.get_enum<ak::Gain>("gain");
    options_.p0 = p.optional<double>("p0").value_or(-1.0);
    if (param_phi_.size() > ak::kMaxOrder) {
      throw std::runtime_error("phi has " + std::to_string(param_phi_.size()) +
                               " coefficients; at most " + std::to_string(ak::kMaxOrder));
    }
  }

  void on_batch(driftflow::PortIndex, const Batch& batch, Context& ctx) override {
    if (samples_in_ == 0 && pending_.empty()) start_stream(batch, ctx);
    samples_in_ += batch.samples();
    if (!filters_.empty()) {
      filter_and_emit(batch, ctx);
      return;
    }
    pending_.emplace_back(&batch);  // held, not copied, until there is a model
    pending_samples_ += batch.samples();
    try_start(ctx, /*end_of_input=*/false);
  }

  void on_model(driftflow::PortIndex, const ModelUpdate& model, Context& ctx) override {
    ak::SentModel sent;
    sent.ar.assign(model.ar().begin(), model.ar().end());
    sent.ma.assign(model.ma().begin(), model.ma().end());
    sent.innovation_variance = model.innovation_variance();
    sent.process_variance = model.process_variance();
    sent.measurement_variance = model.measurement_variance();
    sent.state_ar.assign(model.state_ar().begin(), model.state_ar().end());
    try {
      reading_ = ak::read_sent_model(sent);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("input 'model': ") + e.what());
    }
    model_ = model;
    ++models_received_;
    ctx.log("model " + std::to_string(models_received_) + ": " + reading_.form + ", phi " +
            fmt_list(sent.ar) + (sent.ma.empty() ? "" : ", theta " + fmt_list(sent.ma)) +
            ", sigma2 " + fmt(model.innovation_variance()) + ", q " +
            fmt(model.process_variance()) + ", r " + fmt(model.measurement_variance()) + ", mean " +
            fmt(model.mean()));
    if (!filters_.empty()) {
      notes_.clear();
      for (unsigned c = 0; c < channels_; ++c) {
        const ak::ArModel m = resolve(c);
        if (m.phi.size() == filters_[c]->model().phi.size()) {
          filters_[c]->set_model(m);
        } else {
          // Another order: a new filter, from the model's stationary prior.
          filters_[c] = ak::make_filter(m, options_);
        }
      }
      log_models(ctx, "updated");
      for (const auto& n : notes_) ctx.log(n);
    } else if (!pending_.empty()) {
      try_start(ctx, input_ended_);
    }
  }

  void on_input_end(driftflow::PortIndex port, Context& ctx) override {
    if (port == kModel) {
      model_ended_ = true;
      if (!model_ && waiting_for_model_) {
        if (param_phi_.empty()) {
          throw std::runtime_error(
              "the 'model' input ended without a ModelUpdate and no 'phi' "
              "parameter is given; nothing to filter with");
        }
        ctx.log("the 'model' input ended without a ModelUpdate; using the parameters");
      }
      waiting_for_model_ = false;
    } else {
      input_ended_ = true;
    }
    if (filters_.empty() && !pending_.empty()) try_start(ctx, input_ended_);
  }

  void finish(Context& ctx) override {
    if (filters_.empty() && !pending_.empty()) try_start(ctx, true);
    if (!pending_.empty()) {
      throw std::runtime_error(std::to_string(pending_samples_) +
                               " samples were never filtered: no model arrived");
    }
    if (filters_.empty()) {
      ctx.log("no samples");
      return;
    }
    std::string gains;
    for (const auto& f : filters_) gains += (gains.empty() ? "" : ", ") + fmt_list(f->gain());
    ctx.log("filtered " + std::to_string(samples_in_) + " samples; final gain K = " + gains);
    if (driftflow::live::watched()) publish_live(ctx, /*final=*/true);
    if (!report_file_.empty()) write_report(ctx);
  }

  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, Context&) override { ak::save(*this, out); }
  void restore(driftflow::StateReader& in, Context& ctx) override {
    ak::restore(*this, in, options_);
    if (!pending_.empty()) {
      ctx.log("resumed with " + std::to_string(pending_samples_) + " samples held");
    } else if (!filters_.empty()) {
      ctx.log("resumed after " + std::to_string(samples_in_) + " filtered samples");
    }
  }

 private:
  void start_stream(const Batch& batch, Context& ctx) {
    channels_ = batch.channels();
    rate_ = batch.sample_rate_hz();
    unit_ = batch.unit();
    // Context::connected answers for wired ports; when the `model` input is
    // wired, samples wait for its first model.
    waiting_for_model_ = ctx.connected(kModel) && !model_ended_;
    emit_innovation_ = ctx.connected(kInnovation);
    if (waiting_for_model_ && !model_) {
      ctx.log("holding samples until the first model arrives on 'model'");
    }
  }

  // phi, q, r from the model and the parameters, before any estimate;
  // q, r < 0 where neither gives them.
  struct Known {
    bool phi_known = false;  // phi empty and known: AR(0)
    std::vector<double> phi;
    double q = -1.0, r = -1.0;
    std::vector<std::string> source = {"parameter", "parameter", "parameter"};
    std::string note;
  };

  Known known() const {
    Known k;
    k.phi = param_phi_;
    k.phi_known = !param_phi_.empty();
    k.q = param_q_.value_or(-1.0);
    k.r = param_r_.value_or(-1.0);
    if (model_) {
      k.phi = reading_.phi;
      k.phi_known = true;
      k.source[0] = "model";
      if (reading_.q > 0) k.q = reading_.q, k.source[1] = "model";
      if (reading_.r > 0) k.r = reading_.r, k.source[2] = "model";
      k.note = reading_.note;
      // AR(0) and neither q nor r: white data say q + r = sigma2 and no more;
      // r = 0 (pass z through) keeps the data. No estimate (no buffering).
      const double sigma2 = model_->innovation_variance();
      if (k.phi.empty() && k.q < 0 && k.r < 0 && sigma2 > 0) {
        k.q = sigma2, k.source[1] = "model (innovation variance)";
        k.r = 0.0, k.source[2] = "assumed (white state)";
        k.note = (k.note.empty() ? "" : k.note + "; ") + kWhiteStateNote;
      }
    }
    return k;
  }

  bool need_estimate() const {
    const Known k = known();
    return !(k.phi_known && k.q >= 0 && k.r >= 0);
  }

  void add_note(unsigned c, const std::string& note) {
    if (note.empty()) return;
    notes_.push_back("channel " + std::to_string(c) + ": " + note);
  }

  // The model for channel c from the sources in priority order.
  ak::ArModel resolve(unsigned c) {
    Known k = known();
    source_ = k.source;
    add_note(c, k.note);
    if ((k.q < 0 || k.r < 0) && autocov_.empty() && c < filters_.size()) {
      // A later model without variances, and no data were kept for an
      // estimate: keep the variances in use.
      if (k.q < 0) k.q = filters_[c]->model().q, source_[1] = "previous model";
      if (k.r < 0) k.r = filters_[c]->model().r, source_[2] = "previous model";
    }
    if (k.phi_known && k.q >= 0 && k.r >= 0) return {k.phi, k.q, k.r};
    if (autocov_.empty()) throw std::logic_error("ar_kalman: estimate without data");
    ak::Estimate e;
    if (k.phi_known && k.phi.empty()) {
      e = ak::estimate_white_state(k.q, k.r, autocov_[c], estimate_used_);
    } else {
      try {
        e = ak::estimate_from_autocovariance(k.phi_known ? k.phi : std::vector<double>{}, k.q, k.r,
                                             autocov_[c], estimate_used_);
      } catch (const std::runtime_error& err) {
        // A model that came with its innovation variance can always be
        // filtered: all of it process noise (r = 0) is the ARMA model's own
        // reading, and passes z through. Only a model from the parameters
        // stops the graph with the reason.
        if (!model_ || !(model_->innovation_variance() > 0)) throw;
        const ak::ArModel m{k.phi, k.q >= 0 ? k.q : model_->innovation_variance(),
                            k.r >= 0 ? k.r : 0.0};
        if (k.q < 0) source_[1] = "model (innovation variance)";
        if (k.r < 0) source_[2] = "assumed (no estimate)";
        add_note(c, std::string("q/r estimate failed (") + err.what() +
                        "); using the model's innovation variance as q and r = 0");
        return m;
      }
    }
    if (e.phi_estimated) source_[0] = "estimated";
    if (e.q_estimated) source_[1] = "estimated";
    if (e.r_estimated) source_[2] = "estimated";
    add_note(c, e.note);
    if (e.q_relative_se > 0.2) {
      add_note(c, "q and r are poorly determined by " + std::to_string(e.samples) +
                      " samples (relative standard error of q ~" + fmt(100 * e.q_relative_se) +
                      " %): with phi this small, AR part and white noise look alike; give "
                      "q and r if they are known");
    }
    return e.model;
  }

  void try_start(Context& ctx, bool end_of_input) {
    if (waiting_for_model_ && !model_) return;
    if (need_estimate()) {
      const bool enough = estimate_samples_ > 0 && pending_samples_ >= estimate_samples_;
      if (!enough && !end_of_input) {
        if (!said_buffering_) {
          ctx.log("holding samples to estimate the model from " +
                  (estimate_samples_ > 0
                       ? "the first " + std::to_string(estimate_samples_) + " samples"
                       : std::string("the whole stream (output starts at end of input)")));
          said_buffering_ = true;
        }
        return;
      }
      compute_autocovariance();
    }
    notes_.clear();
    filters_.clear();
    for (unsigned c = 0; c < channels_; ++c) {
      try {
        filters_.push_back(ak::make_filter(resolve(c), options_));
      } catch (const std::exception& e) {
        throw std::runtime_error("channel " + std::to_string(c) + ": " + e.what());
      }
    }
    log_models(ctx, "using");
    for (const auto& n : notes_) ctx.log(n);
    for (BatchPtr& held : pending_) {
      filter_and_emit(*held, ctx);
      held.reset();
    }
    pending_.clear();
    pending_.shrink_to_fit();
    restored_pool_.reset();  // the restored batches' memory, all recycled there by now
    pending_samples_ = 0;
  }

  // Autocovariances of the first estimate window, per channel, up to the
  // largest lag any order can need; gathered from the pending batches.
  void compute_autocovariance() {
    const std::size_t n =
        estimate_samples_ > 0 ? std::min(estimate_samples_, pending_samples_) : pending_samples_;
    std::vector<double> window;
    window.reserve(n * channels_);
    for (const BatchPtr& b : pending_) {
      const auto v = b->values();
      const std::size_t take = std::min(v.size(), n * channels_ - window.size());
      window.insert(window.end(), v.begin(), v.begin() + static_cast<std::ptrdiff_t>(take));
      if (window.size() == n * channels_) break;
    }
    autocov_.clear();
    for (unsigned c = 0; c < channels_; ++c) {
      autocov_.push_back(ak::autocovariance(window, n, channels_, c, ak::kMaxOrder + 1));
    }
    estimate_used_ = n;
  }

  void filter_and_emit(const Batch& batch, Context& ctx) {
    const std::size_t n = batch.samples();
    std::optional<driftflow::OutputBatch> innovation;
    std::span<double> e;
    if (emit_innovation_) {
      innovation = ctx.allocate_like(kInnovation, batch);
      innovation->set_label("innovation");
      e = innovation->values();
    }
    // z and the output share memory when the filter may write in place: the
    // filter reads z[i] before it writes y[i].
    driftflow::OutputBatch out = ctx.modify(kOut, batch);
    const std::span<double> y = out.values();
    const std::span<const double> z = y;
    for (unsigned c = 0; c < channels_; ++c) filters_[c]->run(z, y, e, n, channels_, c);
    ctx.emit(kOut, std::move(out));
    if (innovation) ctx.emit(kInnovation, std::move(*innovation));
    if (driftflow::live::watched()) publish_live(ctx);
  }

  // The gain and model for a live view, at most four times a second, and
  // once more at the end.
  void publish_live(Context& ctx, bool final = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!final && now - last_published_ < std::chrono::milliseconds(250)) return;
    last_published_ = now;
    nlohmann::json j = {{"plugin", "ar_kalman"}, {"samples", samples_in_}};
    for (unsigned c = 0; c < channels_; ++c) {
      const auto& m = filters_[c]->model();
      j["channels"].push_back(
          {{"gain_k", filters_[c]->gain()}, {"phi", m.phi}, {"q", m.q}, {"r", m.r}});
    }
    driftflow::live::publish(ctx.node_name(), j.dump());
  }

  void log_models(Context& ctx, const char* verb) {
    const bool steady = options_.gain == ak::Gain::kSteady;
    for (unsigned c = 0; c < channels_; ++c) {
      const auto& m = filters_[c]->model();
      ctx.log(std::string(verb) + (channels_ > 1 ? " (channel " + std::to_string(c) + ")" : "") +
              ": phi " + fmt_list(m.phi) + " (" + source_[0] + "), q " + fmt(m.q) + " (" +
              source_[1] + "), r " + fmt(m.r) + " (" + source_[2] + "); covariance " +
              (options_.covariance == ak::Covariance::kPaper ? "paper" : "textbook") + ", gain " +
              (steady ? "steady K = " + fmt_list(filters_[c]->gain()) : "adaptive"));
    }
  }

  void write_report(Context& ctx) {
    driftflow::write_file_atomically(ctx.output_dir() / report_file_,
                                     ak::kalman_report(*this, options_).dump(2) + "\n");
  }

  std::vector<double> param_phi_;
  std::optional<double> param_q_, param_r_;
  std::size_t estimate_samples_;
  std::string report_file_;
  ak::FilterOptions options_;
  // Live figures only: not saved (a resumed run publishes at once).
  std::chrono::steady_clock::time_point last_published_{};
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "ar_kalman";
  // The constructor refuses the AR order.
  info.check_params = driftflow::check_by_constructing<ArKalmanNode>;
  info.version = "2.0.0";
  info.summary = "Kalman filter for an AR(p) drift model plus white measurement noise";
  info.ports = {
      port(kIn, "measurements z (centered), any channel count"),
      port(kModel,
           "ModelUpdate: phi (ar), q (process_variance), r (measurement_variance); any ARMA(p,q): "
           "AR(0) is a white state, MA terms are left out with a note; samples wait for the "
           "first one, later ones update the filter")
          .unit_like("in"),
      port(kOut, "filtered estimate of x").unit_of_input("in"),
      port(kInnovation, "innovations z - x^- (optional)").unit_of_input("in"),
  };
  // Variances up to 1e100: the Riccati step squares P (at least q) and adds
  // r, which stays finite there; a variance of 1e308 would make the gain
  // inf/inf. No sensor's variance, in any unit, comes near the bound.
  constexpr double kMaxVariance = 1e100;
  info.params = {
      param("phi", ParamType::kDoubleList, "",
            "AR coefficients phi_1..phi_p (empty: from 'model', else AR(1) estimated as "
            "c(2)/c(1))")
          .range(-10, 10),
      param("q", ParamType::kDouble, "", "process variance (empty: from 'model' or estimated)")
          .range(0, kMaxVariance),
      param("r", ParamType::kDouble, "", "measurement variance (empty: from 'model' or estimated)")
          .range(0, kMaxVariance),
      param("covariance", ParamType::kString, "textbook",
            "textbook: P- = Phi P Phi' + Q; paper: the study's P- = P + Q")
          .one_of({"textbook", "paper"}),
      param("gain", ParamType::kString, "adaptive",
            "adaptive: full recursion; steady: constant gain from the Riccati equation")
          .one_of({"adaptive", "steady"}),
      param("p0", ParamType::kDouble, "",
            "initial covariance p0 * I (empty: the model's stationary state covariance)")
          .range(0, kMaxVariance),
      param("estimate_samples", ParamType::kInt, "0",
            "samples used to estimate missing phi/q/r (0: the whole stream, buffered)")
          .range(0, {}),
      param("report_file", ParamType::kString, "kalman.json",
            "file in the output folder with the model used (empty: none)")
          .writes_file(),
  };
  info.description =
      "Estimation of missing q, r: autocovariances c(h) of z; with g(h) the AR autocovariance "
      "for unit innovation variance, q = sum_{h=1..p} c(h) g(h) / sum g(h)^2 and "
      "r = c(0) - q g(0) (for AR(1): q = (1 - phi^2) c(1) / phi). Data that cannot separate q "
      "from r (white data, wrong sign) stop the graph with the reason when phi is a parameter; "
      "with a model on 'model' the filter falls back to q = its innovation variance, r = 0, and "
      "says so. An AR(0) model (white noise, ARMA(0,0)) is a white state: constant gain "
      "K = q / (q + r), z passed through when r = 0 (q and r are not identifiable from white "
      "data; without them r = 0 is used and said). kalman.json holds phi, q, r, where each came "
      "from, the model received, the gain, the prior variance and the filter form, per channel.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<ArKalmanNode>(p); })
