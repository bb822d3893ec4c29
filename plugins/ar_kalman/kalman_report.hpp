#pragma once
// ar_kalman's report (kalman.json) and the number formats its log shares.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "filter_state.hpp"

namespace ar_kalman {

std::string fmt(double v);  // %.6g
std::string fmt_list(const std::vector<double>& v);
// What the filter does, in words.
std::string describe_filter(const KalmanFilter& f, const FilterOptions& options);
nlohmann::json kalman_report(const NodeState& state, const FilterOptions& options);

}  // namespace ar_kalman
