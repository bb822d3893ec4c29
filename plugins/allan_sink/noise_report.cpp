#include "noise_report.hpp"

#include <cmath>
#include <cstdio>

#include "allan_summary.hpp"
#include "driftflow/text.hpp"

namespace allan {

using driftflow::csv_field;
using driftflow::shortest_text;
namespace {

// A number that is not there (no standard error, no bound) is an empty field.
std::string number_field(double v) { return std::isfinite(v) ? shortest_text(v) : std::string(); }

nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

nlohmann::ordered_json expressed_json(NoiseTerm term, const RateUnit& unit, double value,
                                      double g) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Expressed& e : express(term, unit, value, g)) {
    list.push_back({{"value", finite_or_null(e.value)}, {"unit", e.unit}});
  }
  return list;
}

nlohmann::ordered_json noise_fit_json(const NoiseFit& fit, const std::string& unit, double g) {
  const RateUnit rate_unit = parse_rate_unit(unit, g);
  nlohmann::ordered_json j;
  j["model"] =
      "AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2 "
      "(IEEE Std 952-1997 Annex C, IEEE Std 1293-1998)";
  j["method"] =
      "weighted least squares in AVAR over every curve point, each coefficient squared "
      "non-negative (exact, over all subsets of terms); point variance AVAR^2 (2 / EDF + e^2) "
      "with the model's AVAR, the NIST SP 1065 Table 5 EDF of the dominant term's noise type and "
      "model error e, reweighted until the coefficients settle; standard errors from the "
      "weighted normal equations, scaled by sqrt(reduced chi2) when it exceeds 1";
  j["quantity"] = quantity_name(rate_unit.quantity);
  j["points"] = fit.points;
  j["chi2"] = fit.chi2;
  j["dof"] = fit.dof;
  j["reduced_chi2"] = fit.reduced_chi2;
  j["errors_scaled"] = fit.errors_scaled;
  j["iterations"] = fit.iterations;
  nlohmann::ordered_json terms;
  for (NoiseTerm t : kNoiseTerms) {
    const FittedTerm& f = fit.term(t);
    nlohmann::ordered_json e;
    e["symbol"] = term_symbol(t);
    e["name"] = term_name(t, rate_unit.quantity);
    e["formula"] = term_formula(t);
    e["enabled"] = f.enabled;
    e["resolved"] = f.resolved;
    e["value"] = f.value;
    e["std_error"] = f.std_error;
    e["unit"] = stream_term_unit(t, unit);
    e["in"] = expressed_json(t, rate_unit, f.value, g);
    e["std_error_in"] = expressed_json(t, rate_unit, f.std_error, g);
    e["upper_bound"] = finite_or_null(f.upper_bound);
    if (std::isfinite(f.upper_bound)) {
      e["upper_bound_in"] = expressed_json(t, rate_unit, f.upper_bound, g);
    }
    e["upper_bound_note"] =
        "largest value whose contribution alone stays below every point's upper confidence end";
    if (f.dominant_points > 0) {
      e["dominates_tau_s"] = {f.dominant_tau_first, f.dominant_tau_last};
      e["dominant_points"] = f.dominant_points;
    } else {
      e["dominates_tau_s"] = nullptr;
      e["dominant_points"] = 0;
    }
    if (!f.resolved) {
      e["note"] = f.enabled ? "not resolved: the fit is best without this term; see upper_bound"
                            : "left out of the fit (disabled)";
    }
    terms[term_key(t)] = e;
  }
  j["terms"] = terms;
  j["model_adev"] = fit.model_adev;
  return j;
}

std::string noise_table_csv(const std::vector<StreamResult>& results, double g) {
  std::string out =
      "label,unit,quantity,term,symbol,method,resolved,value,std_error,upper_bound,value_unit\n";
  for (const auto& r : results) {
    const RateUnit rate_unit = parse_rate_unit(r.unit, g);
    auto row = [&](NoiseTerm t, const char* method, bool resolved, double value, double error,
                   double bound) {
      const auto values = express(t, rate_unit, value, g);
      const auto errors = express(t, rate_unit, error, g);
      const auto bounds = express(t, rate_unit, bound, g);
      for (std::size_t k = 0; k < values.size(); ++k) {
        out += csv_field(r.label) + "," + csv_field(r.unit) + "," +
               quantity_name(rate_unit.quantity) + "," +
               csv_field(term_name(t, rate_unit.quantity)) + "," + term_symbol(t) + "," +
               csv_field(method) + "," + (resolved ? "1" : "0") + "," +
               number_field(values[k].value) + "," + number_field(errors[k].value) + "," +
               number_field(bounds[k].value) + "," + csv_field(values[k].unit) + "\n";
      }
    };
    for (NoiseTerm t : kNoiseTerms) {
      const FittedTerm& f = r.fit.term(t);
      row(t, "fit", f.resolved, f.value, f.std_error, f.upper_bound);
    }
    const double nan = std::nan("");
    const BiasInstability& b = r.summary.bias;
    row(NoiseTerm::kBiasInstability, "minimum", true, b.adev, nan, nan);
    row(NoiseTerm::kBiasInstability, "minimum/0.664", true, b.adev / kIeee952FlickerFactor, nan,
        nan);
    const SlopeLine& vrw = r.summary.velocity_random_walk;
    row(NoiseTerm::kWhite, "slope -1/2 at 1 s", vrw.found, vrw.found ? vrw.value : nan, nan, nan);
    const SlopeLine& rrw = r.summary.rate_random_walk;
    row(NoiseTerm::kRateRandomWalk, "slope +1/2 at 3 s", rrw.found, rrw.found ? rrw.value : nan,
        nan, nan);
  }
  return out;
}

std::vector<std::string> noise_log_lines(const std::vector<StreamResult>& results, double g) {
  std::vector<std::string> lines;
  for (const auto& r : results) {
    const RateUnit rate_unit = parse_rate_unit(r.unit, g);
    std::string line = r.label + " (" + quantity_name(rate_unit.quantity) + ") fit:";
    for (NoiseTerm t : kNoiseTerms) {
      const FittedTerm& f = r.fit.term(t);
      if (!f.enabled) continue;
      const auto values = express(t, rate_unit, f.value, g);
      const auto errors = express(t, rate_unit, f.std_error, g);
      char text[160];
      if (f.resolved) {
        // The last unit is the datasheet one where there is one.
        const std::size_t k = values.size() > 1 ? 1 : 0;
        std::snprintf(text, sizeof text, " %s %.4g +- %.2g %s;", term_symbol(t), values[k].value,
                      errors[k].value, values[k].unit.c_str());
      } else {
        std::snprintf(text, sizeof text, " %s -;", term_symbol(t));
      }
      line += text;
    }
    char tail[64];
    std::snprintf(tail, sizeof tail, " (reduced chi2 %.3g)", r.fit.reduced_chi2);
    lines.push_back(line + tail);
  }
  return lines;
}

}  // namespace allan
