#pragma once
// "Did you mean" suggestions for unknown plugin, parameter and port names.
#include <string>
#include <vector>

namespace driftflow {

// Candidates within a small edit distance of `name` (or containing it), best first.
std::vector<std::string> close_matches(const std::string& name,
                                       const std::vector<std::string>& candidates);

// ", did you mean a or b?" or "" when there is nothing close.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace driftflow
