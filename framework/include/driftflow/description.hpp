#pragma once
// What a plugin declares about itself: name, version, summary, ports and
// typed parameters. The role (source, filter, sink) follows from the
// ports. The engine validates graphs against this before any node runs,
// and `driftflow plugins NAME` prints it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "driftflow/ports.hpp"

namespace driftflow {

class Params;

enum class NodeRole { kSource, kFilter, kSink };
enum class PortDirection { kInput, kOutput };
enum class ParamType { kInt, kDouble, kString, kBool, kDoubleList };
// A string parameter that names a file: read from (relative to the working
// folder), or written (relative to the run's output folder). Validation
// refuses two nodes that would write one file, and a node that would write
// a file the graph reads.
enum class FileUse { kNone, kReads, kWrites };

struct PortSpec {
  std::string name;
  PortDirection direction = PortDirection::kInput;
  MessageKind kind = MessageKind::kBatch;
  bool optional = false;
  std::string help;
  PortIndex index = 0;  // among the inputs, or among the outputs
  // Every stream is finite where it enters a graph (sources refuse NaN and
  // infinity), so the engine stops a run when a node emits a non-finite
  // value on an output: an overflow or a 0/0 in that node, named there
  // rather than found as NaN rows in a result. An output whose values may
  // be non-finite by design (a gap marker, say) declares it.
  bool may_emit_non_finite = false;
  PortSpec& allow_non_finite() {
    may_emit_non_finite = true;
    return *this;
  }
};

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  // Default as text, converted like a value in a graph file. Empty together
  // with required = false means "not given" (Params::optional is empty).
  std::string default_value;
  std::string help;
  bool required = false;
  std::optional<double> min;  // inclusive bounds for int, double and list items
  std::optional<double> max;
  // Allowed values of a string parameter; Params::get_enum returns the
  // position of the given one, so list them in the order of the enum.
  std::vector<std::string> choices;
  FileUse file = FileUse::kNone;

  // Fluent refinements: param("phi", ParamType::kDouble, "0.9", "...").range(-1, 1)
  ParamSpec& range(std::optional<double> lo, std::optional<double> hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& one_of(std::vector<std::string> allowed) {
    choices = std::move(allowed);
    return *this;
  }
  ParamSpec& require() {
    required = true;
    return *this;
  }
  ParamSpec& reads_file() {
    file = FileUse::kReads;
    return *this;
  }
  ParamSpec& writes_file() {
    file = FileUse::kWrites;
    return *this;
  }
};

inline ParamSpec param(std::string name, ParamType type, std::string default_value,
                       std::string help) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = type;
  spec.default_value = std::move(default_value);
  spec.help = std::move(help);
  return spec;
}

struct PluginInfo {
  std::string name;
  std::string version;
  std::string summary;
  std::vector<PortSpec> ports;
  std::vector<ParamSpec> params;
  // Extra text for `driftflow plugins NAME` (what is reported, modes, files).
  std::string description;
  // Joint checks of the parameters, each already valid on its own (a size
  // that is a product of two, a bound that depends on another parameter):
  // "" when the set can work, else what cannot, naming the parameters.
  // Validation calls it, so `validate` refuses what creating the node would.
  std::string (*check_params)(const Params& params) = nullptr;

  NodeRole role() const;
};

// A port's entry in the description, from its handle.
template <class M>
PortSpec port(const Input<M>& handle, std::string help) {
  return {std::string(handle.name), PortDirection::kInput, kind_of<M>(),
          handle.optional,          std::move(help),       handle.index};
}
template <class M>
PortSpec port(const Output<M>& handle, std::string help) {
  return {std::string(handle.name), PortDirection::kOutput, kind_of<M>(),
          handle.optional,          std::move(help),        handle.index};
}

// "" when the ports are declared consistently (each direction indexed 0, 1,
// ... in the order listed, names unique), else what is wrong.
std::string port_problem(const PluginInfo& info);

const char* to_string(NodeRole role);
const char* to_string(MessageKind kind);
const char* to_string(ParamType type);

}  // namespace driftflow
