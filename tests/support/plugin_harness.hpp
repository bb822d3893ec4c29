#pragma once
// A graph around one plugin, for the tests and the fuzz target that run
// every plugin on parameter sets they draw (tests/reliability/
// param_property_test.cpp, fuzz/fuzz_plugin_params.cpp): the plugin as node
// "x", a short simulated stream on each of its sample inputs, each sample
// output into a null sink. Header-only: the fuzz build has no test library.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "driftflow/description.hpp"
#include "driftflow/text.hpp"

namespace driftflow::testing {

inline std::string param_line(const std::string& key, const std::string& value) {
  return " param { key: \"" + key + "\" value: \"" + value + "\" }";
}

// A value of `spec` inside its declared range, as text: `pick` 0 keeps the
// default (""), 1 the lower end, 2 the upper end, 3 and more a point `unit`
// (in [0, 1]) of the way between them, evenly in magnitude where both ends
// are positive; a choice or a bool by `unit`. Open ends are taken as +-1e12.
inline std::string value_in_range(const ParamSpec& spec, int pick, double unit) {
  if (pick == 0) return {};
  if (spec.type == ParamType::kBool) return unit < 0.5 ? "true" : "false";
  if (!spec.choices.empty()) {
    const auto k = static_cast<std::size_t>(unit * static_cast<double>(spec.choices.size()));
    return spec.choices[std::min(k, spec.choices.size() - 1)];
  }
  if (spec.type != ParamType::kInt && spec.type != ParamType::kDouble) return {};
  const double lo = spec.min.value_or(-1e12), hi = spec.max.value_or(1e12);
  double v = pick == 1 ? lo : pick == 2 ? hi : 0.0;
  if (pick >= 3) {
    v = lo > 0.0 ? std::exp(std::log(lo) + unit * (std::log(hi) - std::log(lo)))
                 : lo + unit * (hi - lo);
  }
  if (spec.type == ParamType::kInt) {
    v = std::clamp(std::round(v), std::ceil(lo), std::floor(hi));
    return std::to_string(static_cast<long long>(v));
  }
  return shortest_text(std::clamp(v, lo, hi));
}

// The graph text. `value_of` gives each parameter's value ("" for the
// default); a parameter that reads a file gets `record`, one that writes a
// file keeps its default, and `on_stop` is "abandon" so that a stop request
// ends every run promptly.
inline std::string graph_around(const PluginInfo& info, const std::string& record, int feed_samples,
                                const std::function<std::string(const ParamSpec&)>& value_of) {
  std::string node = "node { name: \"x\" plugin: \"" + info.name + "\"";
  std::string rest;
  bool feeds = false;
  for (const auto& port : info.ports) {
    if (port.kind != MessageKind::kBatch) continue;
    if (port.direction == PortDirection::kInput) {
      node += " input_stream: \"" + port.name + ":sim\"";
      feeds = true;
    } else {
      node += " output_stream: \"" + port.name + ":out_" + port.name + "\"";
      rest += "node { name: \"sink_" + port.name + "\" plugin: \"null_sink\" input_stream: \"out_" +
              port.name + "\"" + param_line("quiet", "true") + " }\n";
    }
  }
  for (const auto& spec : info.params) {
    const std::string value = spec.file == FileUse::kReads    ? record
                              : spec.file == FileUse::kWrites ? std::string()
                              : spec.name == "on_stop"        ? std::string("abandon")
                                                              : value_of(spec);
    if (!value.empty()) node += param_line(spec.name, value);
  }
  node += " }\n";
  if (feeds) {
    rest += "node { name: \"sim\" plugin: \"mems_sim_source\" output_stream: \"sim\"" +
            param_line("samples", std::to_string(feed_samples)) + param_line("batch_size", "256") +
            param_line("white_density", "0.002") + param_line("ar_phi", "0.9") +
            param_line("ar_sigma", "0.001") + param_line("seed", "3") + " }\n";
  }
  return "name: \"harness\"\n" + node + rest;
}

}  // namespace driftflow::testing
