#pragma once
// The typed parameters of one node, already validated against the plugin's
// ParamSpecs (type, range, choices) by the engine before the node is built.
//
//   const double phi = p.get<double>("phi");
//   const std::optional<double> q = p.optional<double>("q");  // empty: not given, no default
//   const auto mode = p.get_enum<Mode>("mode");               // position in the choices
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "driftflow/description.hpp"

namespace driftflow {

class Params {
 public:
  Params() = default;
  Params(std::string node_name, std::vector<ParamSpec> specs,
         std::map<std::string, std::string> values);

  // T is std::int64_t, double, bool, std::string or std::vector<double>,
  // as declared. Throws when a parameter without default was not given.
  template <class T>
  T get(const std::string& name) const;
  // Empty when the parameter was not given and has no default.
  template <class T>
  std::optional<T> optional(const std::string& name) const {
    if (!has(name)) return std::nullopt;
    return get<T>(name);
  }
  // A string parameter with choices, as the enum whose values are listed
  // in the same order as the choices.
  template <class Enum>
  Enum get_enum(const std::string& name) const {
    return static_cast<Enum>(choice_index(name));
  }

  // True when the graph (or --set) gave the parameter, or it has a default.
  bool has(const std::string& name) const;
  // True only when the graph or --set gave it explicitly.
  bool given(const std::string& name) const;

  const std::string& node_name() const { return node_name_; }

 private:
  const std::string& raw(const std::string& name, ParamType expected) const;
  std::size_t choice_index(const std::string& name) const;
  std::string node_name_;
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::string> given_;
};

template <>
std::int64_t Params::get<std::int64_t>(const std::string& name) const;
template <>
double Params::get<double>(const std::string& name) const;
template <>
bool Params::get<bool>(const std::string& name) const;
template <>
std::string Params::get<std::string>(const std::string& name) const;
template <>
std::vector<double> Params::get<std::vector<double>>(const std::string& name) const;

// Converts text to a value of the parameter's type. Throws ParamError with
// "expected ..., got ..." when the text does not fit the type, range or
// choices. Shared by graph validation, --set and Params::get.
struct ParamError {
  std::string message;
};
std::int64_t parse_int(const std::string& text);
double parse_double(const std::string& text);
bool parse_bool(const std::string& text);
std::vector<double> parse_double_list(const std::string& text);
// Returns an empty string when `text` is valid for `spec`, else the reason.
std::string check_param_value(const ParamSpec& spec, const std::string& text);

}  // namespace driftflow
