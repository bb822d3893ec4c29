#include "allan_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

#include "driftflow/text.hpp"
#include "noise_report.hpp"
#include "noise_units.hpp"

namespace allan {

using driftflow::csv_field;
using driftflow::shortest_text;
namespace {

nlohmann::ordered_json or_null(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

std::string with_unit(const std::string& unit, const char* suffix) {
  return (unit.empty() ? std::string("1") : unit) + suffix;
}

nlohmann::ordered_json line_json(const SlopeLine& line, const std::string& unit, double g,
                                 const char* unit_suffix, const char* mg_unit, const char* what) {
  nlohmann::ordered_json j;
  j["slope"] = line.slope;
  j["read_at_tau_s"] = line.read_tau;
  j["unit"] = with_unit(unit, unit_suffix);
  j["mg_unit"] = mg_unit;
  if (!line.found) {
    j["value"] = nullptr;
    j["mg"] = nullptr;
    j["note"] = std::string("no part of the curve has a slope near ") +
                (line.slope < 0 ? "-1/2" : "+1/2") + " (" + what + " not visible)";
    return j;
  }
  j["value"] = line.value;
  j["mg"] = or_null(to_mg(line.value, unit, g));
  j["fit_points"] = line.points;
  j["fit_tau_range_s"] = {line.tau_first, line.tau_last};
  j["approximate"] = line.approximate;
  if (line.approximate) {
    j["note"] =
        "no run of points within +-0.2 of the slope; read through the point of closest "
        "local slope";
  }
  return j;
}

// For people, not parsers: m/s^2 -> m/s², sqrt -> √.
std::string pretty_unit(const std::string& unit) {
  std::string out = unit;
  for (auto [from, to] :
       {std::pair<const char*, const char*>{"^2", "\xC2\xB2"}, {"^3", "\xC2\xB3"}}) {
    for (auto p = out.find(from); p != std::string::npos; p = out.find(from)) {
      out.replace(p, 2, to);
    }
  }
  return out;
}

}  // namespace

std::optional<double> to_mg(double value, const std::string& unit, double g) {
  const RateUnit u = parse_rate_unit(unit, g);
  if (u.quantity != Quantity::kAcceleration) return std::nullopt;
  return value * u.to_si / g * 1000.0;
}

nlohmann::ordered_json stream_json(const StreamResult& r, double g) {
  const Curve& c = r.curve;
  nlohmann::ordered_json j;
  j["label"] = r.label;
  j["unit"] = r.unit;
  j["sample_rate_hz"] = c.sample_rate_hz;
  j["n"] = c.n;
  j["duration_s"] = static_cast<double>(c.n) / c.sample_rate_hz;
  j["mean"] = c.mean;
  j["estimator"] = "overlapping Allan deviation (NIST SP 1065 eq. 11, allantools oadev)";
  j["ci"] = {{"method", c.ci_method},
             {"confidence", c.confidence > 0.0 ? nlohmann::ordered_json(c.confidence) : nullptr}};
  auto column = [&](auto field) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& p : c.points) a.push_back(field(p));
    return a;
  };
  j["tau"] = column([](const CurvePoint& p) { return p.tau; });
  j["m"] = column([](const CurvePoint& p) { return p.m; });
  j["terms"] = column([](const CurvePoint& p) { return p.terms; });
  j["adev"] = column([](const CurvePoint& p) { return p.adev; });
  // An unbounded upper end (EDF out of range) is written as null.
  j["adev_lo"] = column([](const CurvePoint& p) { return p.adev_lo; });
  j["adev_hi"] = column([](const CurvePoint& p) {
    return std::isfinite(p.adev_hi) ? nlohmann::ordered_json(p.adev_hi)
                                    : nlohmann::ordered_json(nullptr);
  });
  if (c.confidence > 0.0) j["edf"] = column([](const CurvePoint& p) { return p.edf; });

  const RateUnit rate_unit = parse_rate_unit(r.unit, g);
  const BiasInstability& b = r.summary.bias;
  nlohmann::ordered_json bias;
  bias["tau"] = b.tau;
  bias["adev"] = b.adev;
  bias["mg"] = or_null(to_mg(b.adev, r.unit, g));
  bias["ieee952_adev"] = b.adev / kIeee952FlickerFactor;
  bias["ieee952_mg"] = or_null(to_mg(b.adev / kIeee952FlickerFactor, r.unit, g));
  bias["ieee952_note"] = "IEEE Std 952 bias-instability coefficient B = min(adev) / 0.664";
  bias["unit"] = r.unit;
  bias["at_end_of_curve"] = b.at_curve_end;
  if (b.at_curve_end) {
    bias["note"] =
        "the curve is still falling at its longest tau: the record is too short to "
        "show the floor, so this is an upper bound";
  }
  bias["convention"] =
      "read-out: the curve's minimum (adev, mg) and IEEE Std 952's B = minimum / 0.664 "
      "(ieee952_adev, ieee952_mg)";
  bias["in"] = expressed_json(NoiseTerm::kBiasInstability, rate_unit, b.adev, g);
  bias["ieee952_in"] =
      expressed_json(NoiseTerm::kBiasInstability, rate_unit, b.adev / kIeee952FlickerFactor, g);
  j["bias_instability"] = bias;
  j["velocity_random_walk"] = line_json(r.summary.velocity_random_walk, r.unit, g, "/sqrt(Hz)",
                                        "mg/sqrt(Hz)", "white rate noise");
  if (rate_unit.quantity == Quantity::kAcceleration && r.summary.velocity_random_walk.found) {
    // The datasheet unit of accelerometer VRW: m/s/sqrt(h) = 60 * m/s^2/sqrt(Hz).
    j["velocity_random_walk"]["m_per_s_per_sqrt_h"] =
        r.summary.velocity_random_walk.value * rate_unit.to_si * 60.0;
  }
  j["rate_random_walk"] = line_json(r.summary.rate_random_walk, r.unit, g, "*sqrt(Hz)",
                                    "mg*sqrt(Hz)", "random walk of the rate");
  j["velocity_random_walk"]["convention"] =
      "read-out: the line sigma = N / sqrt(tau) (slope -1/2) fitted where the curve has that "
      "slope, read at tau = 1 s";
  j["rate_random_walk"]["convention"] =
      "read-out: the line sigma = K sqrt(tau / 3) (slope +1/2) fitted where the curve has that "
      "slope, read at tau = 3 s";
  for (auto [key, line, term] :
       {std::tuple{"velocity_random_walk", &r.summary.velocity_random_walk, NoiseTerm::kWhite},
        std::tuple{"rate_random_walk", &r.summary.rate_random_walk, NoiseTerm::kRateRandomWalk}}) {
    j[key]["name"] = term_name(term, rate_unit.quantity);
    if (line->found) j[key]["in"] = expressed_json(term, rate_unit, line->value, g);
  }
  j["noise_fit"] = noise_fit_json(r.fit, r.unit, g);
  return j;
}

nlohmann::ordered_json report_json(const std::vector<StreamResult>& results, double g,
                                   const std::string& title) {
  nlohmann::ordered_json j;
  j["title"] = title;
  j["g"] = g;
  j["streams"] = nlohmann::ordered_json::array();
  for (const auto& r : results) j["streams"].push_back(stream_json(r, g));
  return j;
}

std::string report_csv(const std::vector<StreamResult>& results) {
  std::string out = "label,unit,tau_s,m,terms,adev,adev_lo,adev_hi,edf\n";
  for (const auto& r : results) {
    for (const auto& p : r.curve.points) {
      // Built from a string, not `"," + std::string&&`: at -O3 GCC 12 reports
      // a false -Wrestrict overlap in that operator+, a known GCC 12 bug.
      std::string line = ",";
      line += shortest_text(p.tau) + "," + std::to_string(p.m) + "," + std::to_string(p.terms) +
              "," + shortest_text(p.adev) + "," + shortest_text(p.adev_lo) + "," +
              shortest_text(p.adev_hi) + "," + shortest_text(p.edf) + "\n";
      // Labels and units are free text: quoted as RFC 4180 asks.
      out += csv_field(r.label) + "," + csv_field(r.unit) + line;
    }
  }
  return out;
}

svgplot::Plot report_plot(const std::vector<StreamResult>& results, double g,
                          const std::string& title) {
  svgplot::Plot plot;
  plot.title = title;
  plot.x.label = "averaging time \xCF\x84 (s)";  // τ
  plot.x.scale = svgplot::Scale::kLog10;
  plot.y.scale = svgplot::Scale::kLog10;
  std::string unit = results.empty() ? "" : results.front().unit;
  for (const auto& r : results) {
    if (r.unit != unit) unit = "mixed units";
  }
  plot.y.label = "Allan deviation \xCF\x83(\xCF\x84)" +  // σ(τ)
                 (unit.empty() ? std::string() : " (" + pretty_unit(unit) + ")");
  static constexpr const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c",
                                            "#ff7f0e", "#9467bd", "#8c564b"};
  std::size_t k = 0;
  for (const auto& r : results) {
    const std::string color = kColors[k++ % (sizeof kColors / sizeof *kColors)];
    const auto& b = r.summary.bias;
    // The numbers go in the legend (they never collide there); the
    // minimum itself is ringed on the curve.
    char legend[200];
    const auto mg = to_mg(b.adev, r.unit, g);
    if (mg) {
      std::snprintf(legend, sizeof legend, "%s: min %.4g mg at %.3g s%s", r.label.c_str(), *mg,
                    b.tau, b.at_curve_end ? " (curve end)" : "");
    } else {
      std::snprintf(legend, sizeof legend, "%s: min %.4g %s at %.3g s%s", r.label.c_str(), b.adev,
                    pretty_unit(r.unit).c_str(), b.tau, b.at_curve_end ? " (curve end)" : "");
    }
    svgplot::Series s;
    s.color = color;
    s.name = legend;
    for (const auto& p : r.curve.points) {
      s.x.push_back(p.tau);
      s.y.push_back(p.adev);
      s.y_lo.push_back(p.adev_lo);
      s.y_hi.push_back(p.adev_hi);
    }
    plot.series.push_back(std::move(s));
    // The fitted -1/2 and +1/2 lines, thin and dashed, over the points they
    // were fitted to and on to the tau they are read at.
    for (const SlopeLine* line : {&r.summary.velocity_random_walk, &r.summary.rate_random_walk}) {
      if (!line->found) continue;
      svgplot::Series fit;
      fit.color = color;
      fit.dashed = true;
      fit.markers = false;
      fit.line_width = 1.0;
      const double lo = std::min(line->tau_first, line->read_tau);
      const double hi = std::max(line->tau_last, line->read_tau);
      for (double tau : {lo, hi}) {
        fit.x.push_back(tau);
        fit.y.push_back(line->value * std::pow(tau / line->read_tau, line->slope));
      }
      plot.series.push_back(std::move(fit));
    }
    // The fitted IEEE model, thin and solid, over the points it was fitted to.
    svgplot::Series model;
    model.color = color;
    model.markers = false;
    model.line_width = 1.0;
    for (std::size_t k = 0; k < r.curve.points.size(); ++k) {
      if (k < r.fit.model_adev.size() && r.fit.model_adev[k] > 0.0) {
        model.x.push_back(r.curve.points[k].tau);
        model.y.push_back(r.fit.model_adev[k]);
      }
    }
    if (model.x.size() > 1) plot.series.push_back(std::move(model));
    plot.annotations.push_back({b.tau, b.adev, "", color});
  }
  return plot;
}

}  // namespace allan
