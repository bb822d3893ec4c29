#include "driftflow/params.hpp"

#include <algorithm>
#include <boost/algorithm/string/trim.hpp>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "driftflow/text.hpp"

namespace driftflow {
namespace {

std::string trimmed(const std::string& text) { return boost::algorithm::trim_copy(text); }

// The shortest text that reads back as v: a bound of 1048576 and a value
// of 1048577 both printed to six digits (1.04858e+06) did not say why the
// value was refused.
std::string format_bound(double v) {
  // Whole numbers in full (1000000, not 1e+06), as int parameters are written.
  if (v != std::trunc(v) || !(std::abs(v) < 1e15)) return shortest_text(v);
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v, std::chars_format::fixed).ptr;
  return std::string(text, end);
}

std::string check_range(const ParamSpec& spec, double v) {
  if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max)) {
    return "expected a value in [" + (spec.min ? format_bound(*spec.min) : "-inf") + ", " +
           (spec.max ? format_bound(*spec.max) : "inf") + "], got " + format_bound(v);
  }
  return {};
}

}  // namespace

std::int64_t parse_int(const std::string& text) {
  const std::string t = trimmed(text);
  std::int64_t value = 0;
  const auto* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, value);
  if (t.empty() || ec != std::errc() || ptr != end) {
    throw ParamError{"expected int, got '" + text + "'"};
  }
  return value;
}

double parse_double(const std::string& text) {
  const std::string t = trimmed(text);
  double value = 0;
  const auto* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, value);
  if (t.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw ParamError{"expected double, got '" + text + "'"};
  }
  return value;
}

bool parse_bool(const std::string& text) {
  const std::string t = trimmed(text);
  if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "0" || t == "no" || t == "off") return false;
  throw ParamError{"expected bool (true/false), got '" + text + "'"};
}

std::vector<double> parse_double_list(const std::string& text) {
  std::vector<double> out;
  std::string t = trimmed(text);
  if (!t.empty() && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  if (trimmed(t).empty()) return out;
  std::stringstream items(t);
  std::string item;
  while (std::getline(items, item, ',')) {
    try {
      out.push_back(parse_double(item));
    } catch (const ParamError&) {
      throw ParamError{"expected a comma-separated list of doubles, got '" + text + "'"};
    }
  }
  return out;
}

std::string check_param_value(const ParamSpec& spec, const std::string& text) {
  try {
    switch (spec.type) {
      case ParamType::kInt:
        return check_range(spec, static_cast<double>(parse_int(text)));
      case ParamType::kDouble:
        return check_range(spec, parse_double(text));
      case ParamType::kBool:
        parse_bool(text);
        return {};
      case ParamType::kDoubleList:
        for (double v : parse_double_list(text)) {
          if (auto why = check_range(spec, v); !why.empty()) return why;
        }
        return {};
      case ParamType::kString:
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
          std::string list;
          for (const auto& c : spec.choices) list += (list.empty() ? "" : "|") + c;
          return "expected one of " + list + ", got '" + text + "'";
        }
        return {};
    }
  } catch (const ParamError& e) {
    return e.message;
  }
  return {};
}

Params::Params(std::string node_name, std::vector<ParamSpec> specs,
               std::map<std::string, std::string> values)
    : node_name_(std::move(node_name)), specs_(std::move(specs)), given_(std::move(values)) {}

bool Params::given(const std::string& name) const { return given_.count(name) != 0; }

bool Params::has(const std::string& name) const {
  if (given(name)) return true;
  for (const auto& spec : specs_) {
    if (spec.name == name) return !spec.default_value.empty();
  }
  return false;
}

const std::string& Params::raw(const std::string& name, ParamType expected) const {
  const ParamSpec* spec = nullptr;
  for (const auto& s : specs_) {
    if (s.name == name) spec = &s;
  }
  if (spec == nullptr) {
    throw std::logic_error("node '" + node_name_ + "': parameter '" + name +
                           "' is not declared by its plugin");
  }
  if (spec->type != expected) {
    throw std::logic_error("node '" + node_name_ + "': parameter '" + name + "' is " +
                           to_string(spec->type) + ", read as " + to_string(expected));
  }
  if (auto it = given_.find(name); it != given_.end()) return it->second;
  // An empty text is a valid string and a valid (empty) list; numbers and
  // flags without a value were simply not given.
  if (spec->default_value.empty() && expected != ParamType::kString &&
      expected != ParamType::kDoubleList) {
    throw std::runtime_error("node '" + node_name_ + "': parameter '" + name +
                             "' is required and was not given");
  }
  return spec->default_value;
}

template <>
std::int64_t Params::get<std::int64_t>(const std::string& name) const {
  return parse_int(raw(name, ParamType::kInt));
}
template <>
double Params::get<double>(const std::string& name) const {
  return parse_double(raw(name, ParamType::kDouble));
}
template <>
std::string Params::get<std::string>(const std::string& name) const {
  return raw(name, ParamType::kString);
}
template <>
bool Params::get<bool>(const std::string& name) const {
  return parse_bool(raw(name, ParamType::kBool));
}
template <>
std::vector<double> Params::get<std::vector<double>>(const std::string& name) const {
  return parse_double_list(raw(name, ParamType::kDoubleList));
}

std::size_t Params::choice_index(const std::string& name) const {
  const std::string& value = raw(name, ParamType::kString);
  for (const auto& spec : specs_) {
    if (spec.name != name) continue;
    for (std::size_t i = 0; i < spec.choices.size(); ++i) {
      if (spec.choices[i] == value) return i;
    }
    throw std::logic_error("node '" + node_name_ + "': parameter '" + name + "' has no choice '" +
                           value + "'");
  }
  throw std::logic_error("node '" + node_name_ + "': parameter '" + name + "' is not declared");
}

}  // namespace driftflow
