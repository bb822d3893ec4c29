#pragma once
// pendulum.json: the fitted parameters with standard errors, fit quality,
// convergence, the initial estimates and the warnings, as one JSON object.
#include <nlohmann/json.hpp>

#include "pendulum_fit.hpp"

namespace pendulum {

// `unit` is the stream's: x0 and offset are given in it.
nlohmann::json report_json(const FitResult& fit, const std::string& unit);

}  // namespace pendulum
