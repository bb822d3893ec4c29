#pragma once
// The noise terms of every stream as result files: the `noise_fit` block of
// allan.json, the table <stem>_noise.csv (one row per stream, term and unit)
// and the lines the sink logs.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "allan_report.hpp"
#include "noise_fit.hpp"
#include "noise_units.hpp"

namespace allan {

// The model, how it was fitted, and per term: resolved or not, the value and
// its standard error in every unit of express(), the upper bound, and the tau
// range where the term dominates; plus the model's ADEV at every curve point.
nlohmann::ordered_json noise_fit_json(const NoiseFit& fit, const std::string& unit, double g);

// A value with its unit list: [{"value": v, "unit": u}, ...].
nlohmann::ordered_json expressed_json(NoiseTerm term, const RateUnit& unit, double value, double g);

// label,unit,quantity,term,symbol,method,resolved,value,std_error,upper_bound,value_unit
// method is "fit" (the IEEE model over the whole curve) or the read-out
// ("minimum", "minimum/0.664", "slope -1/2 at 1 s", "slope +1/2 at 3 s").
std::string noise_table_csv(const std::vector<StreamResult>& results, double g);

// One line per stream for the log: its fitted terms in SI and datasheet units.
std::vector<std::string> noise_log_lines(const std::vector<StreamResult>& results, double g);

}  // namespace allan
