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
#include "driftflow/units.hpp"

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
// Where the unit of an output's stream comes from, so validation knows the
// unit of every stream before anything runs (units.hpp).
enum class OutputUnit {
  kUnknown,     // not known before the run (checked on the first batch instead)
  kFromInput,   // the unit of the input named by unit_source
  kFromParam,   // the value of the string parameter named by unit_source
  kFixed,       // unit_source itself
  kFromPlugin,  // PluginInfo::output_unit computes it (parameters, input units)
};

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

  // Units. An input takes streams whose unit (each channel's) is of one of
  // the classes in accepts_units; kNoUnit among them lets a stream without
  // a unit in. same_unit_as names another input whose stream this one's
  // must equal in unit (a model and the data it filters, two summands).
  // converts_to names the node's string parameter that names the unit the
  // node works in: when it is given, the stream must carry a unit of that
  // unit's class, and the node converts (unit_conversion) and logs the factor.
  UnitClasses accepts_units = kAnyUnit;
  std::string same_unit_as;
  std::string converts_to;
  OutputUnit output_unit = OutputUnit::kUnknown;
  std::string unit_source;  // see OutputUnit

  PortSpec& accepts(UnitClasses classes) {
    accepts_units = classes;
    return *this;
  }
  PortSpec& unit_like(std::string other_input) {
    same_unit_as = std::move(other_input);
    return *this;
  }
  PortSpec& converts_to_unit_of(std::string param_name) {
    converts_to = std::move(param_name);
    return *this;
  }
  PortSpec& unit_of_input(std::string input) {
    output_unit = OutputUnit::kFromInput;
    unit_source = std::move(input);
    return *this;
  }
  PortSpec& unit_from_param(std::string param_name) {
    output_unit = OutputUnit::kFromParam;
    unit_source = std::move(param_name);
    return *this;
  }
  PortSpec& unit_fixed(std::string unit) {
    output_unit = OutputUnit::kFixed;
    unit_source = std::move(unit);
    return *this;
  }
  PortSpec& unit_from_plugin() {
    output_unit = OutputUnit::kFromPlugin;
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

// A file a node writes besides its writes_file() parameters' values
// (PluginInfo::files_written).
struct FileWritten {
  std::string path;
  std::string because;  // "the curves beside report_file", "latency: true"
};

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
  // The files a node writes that its writes_file() parameters do not name
  // as given: a default made of the node's name (csv_sink's <node>.csv for
  // an empty report_file), files beside a named one (allan_sink's .csv,
  // .svg and _noise.csv), a file named after the node (null_sink's
  // <node>_latency.json). Each path is relative to the output folder (or
  // absolute), with what makes the node write it. Validation checks them
  // with the parameters' files, so that no two nodes write one file.
  std::vector<FileWritten> (*files_written)(const Params& params) = nullptr;
  // The unit of an output declared OutputUnit::kFromPlugin, from the
  // parameters and the units of the inputs (by input index; empty where
  // not known before the run): one unit per channel of a simulated IMU,
  // the unit of the channel a node picks. Empty: not known before the run.
  std::optional<std::string> (*output_unit)(
      const Params& params, PortIndex output,
      const std::vector<std::optional<std::string>>& input_units) = nullptr;

  NodeRole role() const;
};

// A port's entry in the description, from its handle.
template <class M>
PortSpec port_spec(std::string_view name, PortDirection direction, bool optional, std::string help,
                   PortIndex index) {
  PortSpec spec;
  spec.name = std::string(name);
  spec.direction = direction;
  spec.kind = kind_of<M>();
  spec.optional = optional;
  spec.help = std::move(help);
  spec.index = index;
  return spec;
}
template <class M>
PortSpec port(const Input<M>& handle, std::string help) {
  return port_spec<M>(handle.name, PortDirection::kInput, handle.optional, std::move(help),
                      handle.index);
}
template <class M>
PortSpec port(const Output<M>& handle, std::string help) {
  return port_spec<M>(handle.name, PortDirection::kOutput, handle.optional, std::move(help),
                      handle.index);
}

// "" when the ports are declared consistently (each direction indexed 0, 1,
// ... in the order listed, names unique), else what is wrong.
std::string port_problem(const PluginInfo& info);

const char* to_string(NodeRole role);
const char* to_string(MessageKind kind);
const char* to_string(ParamType type);

}  // namespace driftflow
