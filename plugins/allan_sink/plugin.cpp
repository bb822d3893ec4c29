// allan_sink: buffers each labelled input stream to its end, then writes the
// overlapping Allan deviation of every stream to allan.json, allan.csv and
// allan.svg in the run's output folder. Thin adapter over allan_sink_core.
#include <algorithm>
#include <array>
#include <boost/algorithm/string/classification.hpp>
#include <boost/algorithm/string/split.hpp>
#include <boost/algorithm/string/trim.hpp>
#include <cmath>
#include <cstdio>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <driftflow/text.hpp>
#include <driftflow/units.hpp>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "allan_curve.hpp"
#include "allan_report.hpp"
#include "allan_summary.hpp"
#include "kalibr_yaml.hpp"
#include "noise_fit.hpp"
#include "noise_report.hpp"
#include "sink_state.hpp"
#include "svg_plot.hpp"

namespace {

// The curves, the plot and the noise terms sit beside the JSON report under
// its stem, so one parameter names all four files.
struct ReportSiblings {
  explicit ReportSiblings(const std::filesystem::path& json)
      : curves(std::filesystem::path(json).replace_extension(".csv")),
        plot(std::filesystem::path(json).replace_extension(".svg")),
        noise_table(
            std::filesystem::path(json).replace_filename(json.stem().string() + "_noise.csv")) {}
  std::filesystem::path curves, plot, noise_table;
};

std::vector<driftflow::FileWritten> files_written(const driftflow::Params& p) {
  const std::filesystem::path json(p.get<std::string>("report_file"));
  if (json.empty()) return {};
  const ReportSiblings beside(json);
  return {{beside.curves.string(), "the curves beside report_file"},
          {beside.plot.string(), "the plot beside report_file"},
          {beside.noise_table.string(), "the noise terms beside report_file"}};
}

// Any scaled quantity has an Allan deviation (an acceleration, an angular
// rate, a fractional frequency, a voltage; without a unit the terms are in
// the stream's own): only raw counts are refused, their scale unknown.
constexpr driftflow::UnitClasses kScaledUnits =
    driftflow::kAnyUnit & ~driftflow::unit_bit(driftflow::UnitClass::kRaw);
constexpr driftflow::Input<driftflow::Samples> kRaw{"raw", 0, driftflow::kOptional};
constexpr driftflow::Input<driftflow::Samples> kFiltered{"filtered", 1, driftflow::kOptional};
constexpr driftflow::Input<driftflow::Samples> kIn{"in", 2, driftflow::kOptional};
// Input names by index; results and files list the streams in this order.
constexpr std::array<std::string_view, 3> kPorts = {kRaw.name, kFiltered.name, kIn.name};
static_assert(kPorts.size() == allan::kInputs);

// "a, b,c" -> {"a", "b", "c"}; "" -> {}.
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  boost::algorithm::split(items, text, boost::algorithm::is_any_of(","));
  for (auto& item : items) boost::algorithm::trim(item);
  return items;
}

// A batch's label or unit names every channel when it lists one entry per
// channel ("ax,ay,az" / "m/s^2,m/s^2,rad/s"); else it is one for all.
std::vector<std::string> per_channel(const std::string& text, unsigned channels) {
  auto items = split_list(text);
  if (channels > 1 && items.size() == channels) return items;
  return {};
}

// Where one channel's result comes from, for the names and the messages.
struct ChannelKey {
  std::size_t port = 0;
  unsigned channel = 0;
};

class AllanSink : public driftflow::Node {
 public:
  explicit AllanSink(const driftflow::Params& p)
      : g_(p.get<double>("g")),
        title_(p.get<std::string>("title")),
        json_file_(p.get<std::string>("report_file")) {
    if (json_file_.empty()) throw std::runtime_error("parameter report_file: give a file name");
    const auto tau = p.get<std::string>("tau");
    options_.grid.kind = allan::parse_grid_kind(tau);
    if (options_.grid.kind == allan::GridKind::kExplicitSeconds) {
      const auto taus = p.optional<std::vector<double>>("taus");
      if (!taus) {
        throw std::runtime_error("parameter taus: tau=list needs a list of taus, e.g. 0.1,1,10");
      }
      for (double tau : *taus) {
        if (!(tau > 0.0)) {
          throw std::runtime_error("parameter taus: every tau must be > 0, got " +
                                   driftflow::shortest_text(tau));
        }
      }
      options_.grid.values = *taus;
      if (p.get<std::string>("taus_in") == "tau0")
        options_.grid.kind = allan::GridKind::kExplicitMultiples;
    } else if (p.given("taus")) {
      throw std::runtime_error("parameter taus is only used with tau=list (tau is '" + tau + "')");
    }
    options_.ci = allan::parse_ci_method(p.get<std::string>("ci"));
    options_.edf_noise = allan::parse_noise_type(p.get<std::string>("edf_noise"));
    options_.confidence = p.get<double>("confidence");
    rate_override_ = p.optional<double>("sample_rate_hz");
    channel_names_ = split_list(p.get<std::string>("channel_names"));
    channel_units_ = split_list(p.get<std::string>("channel_units"));
    // The same rule as the inputs' (kScaledUnits): a unit given here
    // stands for the channel's, so raw counts are refused here too.
    for (const auto& unit : channel_units_) {
      if (driftflow::parse_unit(unit).unit_class == driftflow::UnitClass::kRaw) {
        throw std::runtime_error("parameter channel_units: '" + unit +
                                 "' is raw counts, not a value in a physical unit; scale the "
                                 "channels first (their source's scale and unit)");
      }
    }
    fit_options_.model_error = p.get<double>("fit_model_error");
    fit_options_.enabled.fill(false);
    for (const auto& symbol : split_list(p.get<std::string>("fit_terms"))) {
      bool known = false;
      for (allan::NoiseTerm t : allan::kNoiseTerms) {
        if (symbol == allan::term_symbol(t)) {
          fit_options_.enabled[static_cast<std::size_t>(t)] = known = true;
        }
      }
      if (!known) {
        throw std::runtime_error("parameter fit_terms: '" + symbol +
                                 "' is not a term; use any of Q, N, B, K, R (e.g. N,B,K)");
      }
    }
    if (std::find(fit_options_.enabled.begin(), fit_options_.enabled.end(), true) ==
        fit_options_.enabled.end()) {
      throw std::runtime_error("parameter fit_terms: give at least one of Q, N, B, K, R");
    }
    kalibr_file_ = p.get<std::string>("kalibr_file");
    kalibr_.inflation = p.get<double>("kalibr_inflation");
    kalibr_.rostopic = p.get<std::string>("kalibr_rostopic");
    reference_mg_ = p.get<std::vector<double>>("reference_bias_mg");  // empty: none given
    reference_source_ = p.get<std::string>("reference_source");
  }

  void on_batch(driftflow::PortIndex port, const driftflow::Batch& batch,
                driftflow::Context&) override {
    std::optional<allan::Stream>& stream = streams_.at(port);
    if (!stream) {
      allan::Stream& s = stream.emplace();
      s.label = batch.label().empty() ? std::string(kPorts[port]) : batch.label();
      s.unit = batch.unit();
      s.rate = rate_override_.value_or(batch.sample_rate_hz());
      s.channels = batch.channels();
      s.series.resize(s.channels);
      // A list shorter than the channels seen so far is wrong already: say
      // so now, not after the whole capture (finish() checks the rest).
      channels_seen_ += s.channels;
      check_channel_lists(channels_seen_, /*complete=*/false);
    }
    stream->append(batch.values());
  }

  // Nothing is written before finish(), so nothing needs making durable: the
  // state is the record so far (sink_state.hpp).
  bool can_checkpoint() const override { return true; }
  void save(driftflow::StateWriter& out, driftflow::Context&) override {
    allan::save_streams(streams_, out);
  }
  void restore(driftflow::StateReader& in, driftflow::Context&) override {
    streams_ = allan::restore_streams(in);
    // What on_batch() counted as each stream started (the same parameters
    // checked it then).
    channels_seen_ = 0;
    for (const auto& stream : streams_) {
      if (stream) channels_seen_ += stream->channels;
    }
  }

  void finish(driftflow::Context& ctx) override {
    check_channel_lists(channels_seen_, /*complete=*/true);
    std::vector<allan::StreamResult> results;
    for (std::size_t port = 0; port < kPorts.size(); ++port) {
      if (streams_[port]) add_results(port, *streams_[port], results);
    }
    if (results.empty()) {
      throw std::runtime_error(
          "no samples arrived on any input (raw, filtered or in); connect "
          "at least one");
    }
    // Two ports may carry the same batch label: keep the files unambiguous.
    std::map<std::string, int> seen;
    for (const auto& r : results) ++seen[r.label];
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (seen[results[i].label] > 1) {
        results[i].label += " (" + std::string(kPorts[keys_[i].port]) + ")";
      }
    }

    const auto json_path = ctx.output_dir() / json_file_;
    const ReportSiblings beside(json_path);
    auto report = allan::report_json(results, g_, title_);
    add_references(report);
    driftflow::write_file_atomically(json_path, report.dump(2) + "\n");
    driftflow::write_file_atomically(beside.curves, allan::report_csv(results));
    driftflow::write_file_atomically(beside.plot,
                                     svgplot::render_svg(allan::report_plot(results, g_, title_)));
    driftflow::write_file_atomically(beside.noise_table, allan::noise_table_csv(results, g_));
    const auto named = [&](const std::filesystem::path& file) {
      return driftflow::result_file_name(ctx.output_dir(), file);
    };
    std::string written = named(json_path) + ", " + named(beside.curves) + ", " +
                          named(beside.plot) + ", " + named(beside.noise_table);
    if (!kalibr_file_.empty()) {
      const auto kalibr_path = ctx.output_dir() / kalibr_file_;
      try {
        driftflow::write_file_atomically(
            kalibr_path, allan::kalibr_yaml(allan::kalibr_model(results, g_, kalibr_), kalibr_));
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("parameter kalibr_file: " + std::string(e.what()));
      }
      written += ", " + named(kalibr_path);
    }
    for (const auto& r : results) {
      const auto& b = r.summary.bias;
      const auto mg = allan::to_mg(b.adev, r.unit, g_);
      char line[256];
      std::snprintf(line, sizeof line, "%s: %zu samples at %g Hz, min ADEV %.4g %s%s at tau %.3g s",
                    r.label.c_str(), r.curve.n, r.curve.sample_rate_hz, b.adev, r.unit.c_str(),
                    mg ? (" (" + std::to_string(*mg).substr(0, 8) + " mg)").c_str() : "", b.tau);
      ctx.log(line);
    }
    for (const auto& line : allan::noise_log_lines(results, g_)) ctx.log(line);
    ctx.log("wrote " + written);
  }

 private:
  // channel_names / channel_units list the channels of all connected
  // streams, in port order; a list of the wrong length would silently
  // shift every name, so it is refused. Before every stream has started
  // only a list that is already too short is known to be wrong.
  void check_channel_lists(std::size_t channels, bool complete) const {
    for (const auto& [name, list] : {std::pair{"channel_names", &channel_names_},
                                     std::pair{"channel_units", &channel_units_}}) {
      if (list->empty()) continue;
      if (list->size() < channels || (complete && list->size() != channels)) {
        throw std::runtime_error("parameter " + std::string(name) + " has " +
                                 std::to_string(list->size()) + " entries for " +
                                 std::to_string(channels) +
                                 " channels (one per channel of the connected streams, in the "
                                 "order raw, filtered, in)");
      }
    }
  }

  void add_results(std::size_t port, allan::Stream& s, std::vector<allan::StreamResult>& out) {
    const std::string port_name(kPorts[port]);
    if (!(s.rate > 0.0)) {
      throw std::runtime_error("input " + port_name +
                               ": the stream has no sample rate; set the "
                               "source's sample_rate_hz or this node's sample_rate_hz");
    }
    const auto labels = per_channel(s.label, s.channels);
    const auto units = per_channel(s.unit, s.channels);
    for (unsigned c = 0; c < s.channels; ++c) {
      const std::size_t index = keys_.size();
      allan::StreamResult r;
      if (!channel_names_.empty()) {
        r.label = channel_names_[index];
      } else if (!labels.empty()) {
        r.label = labels[c];
      } else {
        r.label = s.channels == 1 ? s.label : s.label + ".ch" + std::to_string(c + 1);
      }
      r.unit = !channel_units_.empty() ? channel_units_[index] : !units.empty() ? units[c] : s.unit;
      try {
        // Consumes the channel's samples: the record is held once.
        r.curve = allan::compute_curve(std::move(s.series[c]), s.rate, options_);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("input " + port_name + " (stream '" + r.label + "'): " + e.what());
      }
      r.summary = allan::summarize(r.curve);
      r.fit = allan::fit_noise_model(r.curve, fit_options_);
      out.push_back(std::move(r));
      keys_.push_back({port, c});
    }
  }

  // Published values travel in the result file, so that whoever reads it
  // (driftflow report) compares against what the graph declared, and the
  // numbers of one study stay out of the code.
  void add_references(nlohmann::ordered_json& report) const {
    if (reference_mg_.empty()) return;
    auto& streams = report["streams"];
    if (reference_mg_.size() != streams.size()) {
      throw std::runtime_error("parameter reference_bias_mg has " +
                               std::to_string(reference_mg_.size()) + " values for " +
                               std::to_string(streams.size()) + " streams (one per stream, " +
                               "in the order raw, filtered, in)");
    }
    for (std::size_t i = 0; i < streams.size(); ++i) {
      streams[i]["study_reference"] = {{"quantity", "bias_instability"},
                                       {"value", reference_mg_[i]},
                                       {"unit", "mg"},
                                       {"source", reference_source_}};
    }
  }

  double g_;
  std::string title_;
  std::string json_file_;
  allan::CurveOptions options_;
  std::optional<double> rate_override_;
  std::vector<double> reference_mg_;
  std::string reference_source_;
  std::vector<std::string> channel_names_;
  std::vector<std::string> channel_units_;
  allan::FitOptions fit_options_;
  std::string kalibr_file_;
  allan::KalibrOptions kalibr_;
  allan::Streams streams_;         // by input index
  std::vector<ChannelKey> keys_;   // where each result comes from
  std::size_t channels_seen_ = 0;  // of the streams started so far
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "allan_sink";
  info.version = "2.1.0";
  info.summary = "Overlapping Allan deviation of labelled streams -> allan.json, .csv, .svg";
  info.ports = {
      port(kRaw, "stream to analyse, e.g. the centered record").accepts(kScaledUnits),
      port(kFiltered, "stream to analyse, e.g. the Kalman output").accepts(kScaledUnits),
      port(kIn, "stream to analyse (single-stream graphs)").accepts(kScaledUnits),
  };
  info.params = {
      param("tau", ParamType::kString, "octave",
            "tau grid: octave (m = 1,2,4,...), decade (1,2,4,10,20,40,...), all (every m; "
            "O(N^2), refused above 262144 samples) or list (taus)")
          .one_of({"octave", "decade", "all", "list"}),
      param("taus", ParamType::kDoubleList, "", "explicit taus for tau=list (see taus_in)")
          .range(0.0, std::nullopt),
      param("taus_in", ParamType::kString, "seconds",
            "unit of taus: seconds or tau0 (multiples of the sample interval)")
          .one_of({"seconds", "tau0"}),
      param("ci", ParamType::kString, "chi2",
            "confidence interval: chi2 (chi-squared with the NIST SP 1065 Table 5 EDF) or "
            "simple (adev*(1 -/+ 1/sqrt(terms)))")
          .one_of({"chi2", "simple"}),
      param("edf_noise", ParamType::kString, "wfm",
            "noise type assumed for the chi2 EDF: wfm (white rate noise), ffm, rwfm, wpm, fpm")
          .one_of({"wpm", "fpm", "wfm", "ffm", "rwfm"}),
      param("confidence", ParamType::kDouble, "0.682689492137086",
            "two-sided confidence of the chi2 interval (default one sigma)")
          .range(0.01, 0.9999),
      param("g", ParamType::kDouble, "9.80665", "standard gravity for the mg values, m/s^2")
          .range(1e-9, std::nullopt),
      param("title", ParamType::kString, "Allan deviation", "plot title"),
      param("report_file", ParamType::kString, "allan.json",
            "JSON result file in the output folder; the table and the plot are written beside "
            "it with the same stem and .csv / .svg (allan.csv, allan.svg)")
          .writes_file(),
      param("sample_rate_hz", ParamType::kDouble, "",
            "override the streams' sample rate (for sources that do not know it)")
          .range(1e-12, std::nullopt),
      param("reference_bias_mg", ParamType::kDoubleList, "",
            "published bias instability to compare with, mg, one per stream in the order "
            "raw, filtered, in; written to the JSON as each stream's study_reference")
          .range(0.0, std::nullopt),
      param("reference_source", ParamType::kString, "",
            "where reference_bias_mg comes from (publication, sensor, record)"),
      param("channel_names", ParamType::kString, "",
            "names of the channels of all connected streams in port order, comma-separated "
            "(e.g. ax,ay,az,gx,gy,gz); default: the batch label's entries when it lists one per "
            "channel, else label.chN"),
      param("channel_units", ParamType::kString, "",
            "units of the channels, comma-separated like channel_names (e.g. "
            "m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s); default: the batch unit, which may itself "
            "list one unit per channel"),
      param("fit_terms", ParamType::kString, "Q,N,B,K",
            "noise terms of the IEEE 952/1293 model to fit: quantization Q, white noise N, bias "
            "instability B, rate random walk K, rate ramp R (not by default: on the few "
            "long-tau points a random walk and a ramp are hard to tell apart)"),
      param("fit_model_error", ParamType::kDouble, "0.05",
            "relative model error per curve point, added to the estimate's scatter in the fit's "
            "weights (0: statistics only)")
          .range(0.0, 10.0),
      param("kalibr_file", ParamType::kString, "",
            "also write Kalibr's IMU noise file (e.g. imu.yaml) to the output folder: N and K of "
            "the acceleration and angular-rate channels, in SI units")
          .writes_file(),
      param("kalibr_inflation", ParamType::kDouble, "1",
            "factor applied to the four Kalibr noise values (1: as fitted)")
          .range(1e-6, 1e6),
      param("kalibr_rostopic", ParamType::kString, "/imu0",
            "rostopic written into the Kalibr file (set it to your IMU's topic)"),
  };
  info.description =
      "Buffers every connected input to its end of stream, then computes the overlapping Allan "
      "deviation (allantools oadev) per stream and channel. A stream's label is its batches' "
      "label, else the port name. Summary per stream: bias instability (curve minimum, its tau, "
      "in the stream unit and mg, and the IEEE 952 value min/0.664), velocity random walk (-1/2 "
      "slope line at tau = 1 s) and rate random walk (+1/2 slope line at tau = 3 s), and the IEEE "
      "Std 952/1293 model (Q, N, B, K, R) fitted over the whole curve by weighted least squares, "
      "each term with its standard error in SI and datasheet units. Files: report_file "
      "(default allan.json) and, beside it with the same stem, .csv (the curves), .svg "
      "(log-log, error bars, minima marked, fitted model) and _noise.csv (the terms, one row "
      "per channel, term and unit); with kalibr_file also Kalibr's imu.yaml. See docs/allan.md.";
  // The constructor cross-checks the tau grid and its list, the fit terms, ...
  info.check_params = driftflow::check_by_constructing<AllanSink>;
  info.files_written = files_written;
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<AllanSink>(p); })
