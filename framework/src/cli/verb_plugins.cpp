// driftflow plugins [NAME]: the registry, like gst-inspect.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"
#include "host/close_matches.hpp"

namespace driftflow::cli {
namespace {

void print_table(const Registry& registry) {
  const auto plugins = registry.all();
  std::size_t width = 6;
  for (const auto& plugin : plugins) width = std::max(width, plugin->info().name.size());
  std::cout << std::left << std::setw(static_cast<int>(width) + 2) << "plugin" << std::setw(9)
            << "version" << std::setw(8) << "role"
            << "summary\n";
  for (const auto& plugin : plugins) {
    const auto& info = plugin->info();
    std::cout << std::setw(static_cast<int>(width) + 2) << info.name << std::setw(9) << info.version
              << std::setw(8) << to_string(info.role()) << info.summary << '\n';
  }
  std::cout << '\n' << plugins.size() << " plugins; search path:";
  for (const auto& dir : registry.search_path()) std::cout << ' ' << dir.string();
  std::cout << '\n';
}

// One end of a parameter's range as the user would write it: an int
// parameter's bound as an integer, a double's in the shortest text that
// reads back to the same value (0.01, 1e-12; never 0.000000).
std::string bound_text(const ParamSpec& spec, double value) {
  if (spec.type == ParamType::kInt && std::trunc(value) == value && std::fabs(value) < 0x1p63) {
    return std::to_string(static_cast<long long>(value));
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string bounds(const ParamSpec& spec) {
  if (!spec.choices.empty()) {
    std::string text;
    for (const auto& c : spec.choices) text += (text.empty() ? "" : "|") + c;
    return text;
  }
  if (!spec.min && !spec.max) return "";
  std::ostringstream out;
  out << '[' << (spec.min ? bound_text(spec, *spec.min) : "-inf") << ", "
      << (spec.max ? bound_text(spec, *spec.max) : "inf") << ']';
  std::string text = out.str();
  return text;
}

// What a port says about units, for the line under it; "" when nothing.
std::string unit_summary(const PortSpec& port) {
  std::string out;
  const auto add = [&out](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  if (port.direction == PortDirection::kInput) {
    if (port.accepts_units != kAnyUnit) {
      add("accepts " + describe_unit_classes(port.accepts_units) +
          ((port.accepts_units & kNoUnit) ? ", or no unit" : ""));
    }
    if (!port.same_unit_as.empty()) add("same unit as input '" + port.same_unit_as + "'");
    if (!port.converts_to.empty()) {
      add("converted to the unit parameter '" + port.converts_to + "' names, if given");
    }
    return out;
  }
  switch (port.output_unit) {
    case OutputUnit::kUnknown:
      break;
    case OutputUnit::kFromInput:
      add("unit of input '" + port.unit_source + "'");
      break;
    case OutputUnit::kFromParam:
      add("unit from parameter '" + port.unit_source + "'");
      break;
    case OutputUnit::kFixed:
      add("unit '" + port.unit_source + "'");
      break;
    case OutputUnit::kFromPlugin:
      add("unit from the parameters");
      break;
  }
  return out;
}

void print_plugin(const LoadedPlugin& plugin) {
  const auto& info = plugin.info();
  std::cout << info.name << ' ' << info.version << " (" << to_string(info.role()) << ")\n  "
            << info.summary << "\n  file: " << plugin.file().string() << "\n";
  if (!info.description.empty()) std::cout << '\n' << info.description << '\n';
  std::cout << "\nports:\n";
  for (const auto& port : info.ports) {
    std::cout << "  " << (port.direction == PortDirection::kInput ? "in  " : "out ") << std::left
              << std::setw(static_cast<int>(std::max<std::size_t>(13, port.name.size()) + 1))
              << port.name << std::setw(12) << to_string(port.kind)
              << (port.optional ? "optional  " : "          ") << port.help << '\n';
    if (const auto units = unit_summary(port); !units.empty()) {
      std::cout << std::string(42, ' ') << "units: " << units << '\n';
    }
  }
  std::cout << "\nparameters:\n";
  // The name column as wide as the longest name (gyro_bias_instability ran
  // into its type at a fixed 18).
  std::size_t name_width = 16;
  for (const auto& spec : info.params) name_width = std::max(name_width, spec.name.size());
  for (const auto& spec : info.params) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(name_width + 2)) << spec.name
              << std::setw(13) << to_string(spec.type) << "default: "
              << (spec.required
                      ? "(required)"
                      : (spec.default_value.empty() ? "(none)" : "\"" + spec.default_value + "\""));
    const std::string range = bounds(spec);
    if (!range.empty()) std::cout << "  allowed: " << range;
    std::cout << "\n      " << spec.help << '\n';
  }
}

int plugins_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  GraphOptions options;
  std::string name;
  po::options_description description("plugins options");
  description.add_options()("name", po::value(&name), "show one plugin's ports and parameters");
  add_graph_options(description, options);
  po::positional_options_description positional;
  positional.add("name", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(args, "driftflow plugins [NAME] [--plugin-path DIR]", description,
                                  positional, vm)) {
    return *code;
  }
  const Registry registry = make_registry(options);
  for (const auto& problem : registry.problems()) std::cerr << "warning: " << problem << '\n';
  if (name.empty()) {
    print_table(registry);
    return kExitOk;
  }
  auto plugin = registry.find(name);
  if (!plugin) {
    std::vector<std::string> names;
    for (const auto& p : registry.all()) names.push_back(p->info().name);
    std::cerr << "driftflow: no plugin named '" << name << "'" << did_you_mean(name, names) << '\n';
    return kExitUsage;
  }
  print_plugin(*plugin);
  return kExitOk;
}

const RegisterVerb registered{
    {"plugins", "list plugins, or show one with its ports and parameters", plugins_verb}};

}  // namespace
}  // namespace driftflow::cli
