#include "graph/stream_units.hpp"

#include <algorithm>

#include "driftflow/params.hpp"
#include "driftflow/units.hpp"

namespace driftflow {
namespace {

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

std::string carried(const std::string& unit) {
  return unit.empty() ? "carries no unit" : "carries " + in_quotes(unit);
}

bool has_param(const PluginInfo& info, const std::string& name) {
  return std::any_of(info.params.begin(), info.params.end(),
                     [&](const ParamSpec& p) { return p.name == name; });
}

class UnitResolver {
 public:
  UnitResolver(ResolvedGraph& graph, const std::vector<SourceLocation>& network_where)
      : graph_(graph), network_where_(network_where) {}

  std::vector<std::string> run() {
    units_of_received_streams();
    for (const std::size_t n : graph_.topological_order) {
      const auto& node = graph_.nodes[n];
      try {
        const Params params(node.name, node.plugin->info().params, node.params);
        note_unknown_units(node, params);
        check_inputs(node, params);
        set_outputs(node, params);
      } catch (const std::exception& e) {
        add(node.where, "node " + in_quotes(node.name) + ": " + e.what());
      }
    }
    check_sent_streams();
    return problems_;
  }

 private:
  void add(const SourceLocation& where, const std::string& text) {
    problems_.push_back(where.prefix() + text);
  }

  // A unit the table does not know is carried as text: nothing converts
  // it, and a port that takes only some classes refuses it. That is meant
  // for units of other quantities (`V`, a time column's `s`), but one that
  // differs from a unit of the table only by its case or a missing square
  // (`G`, `MG`, `m/s`) is more often a misspelling that would pass silently
  // and give, say, an Allan report without its mg columns: said, not
  // refused (likely_meant_unit).
  void note_unknown_units(const SourceLocation& where, const std::string& parameter,
                          const std::string& text) {
    for (const std::string& unit : split_units(text)) {
      const auto known = likely_meant_unit(unit);
      if (!known) continue;
      std::string line = where.prefix() + parameter + ": unit " + in_quotes(unit) +
                         " is not one driftflow knows (docs/units.md), so nothing converts it; "
                         "did you mean " +
                         in_quotes(*known) + "?";
      if (std::find(graph_.warnings.begin(), graph_.warnings.end(), line) == graph_.warnings.end())
        graph_.warnings.push_back(std::move(line));
    }
  }

  // Every unit a node is given: its text parameters named like one
  // (`unit`, `gyro_unit`, `channel_units`).
  void note_unknown_units(const ResolvedNode& node, const Params& params) {
    for (const auto& p : node.plugin->info().params) {
      const bool named_unit = p.name.ends_with("unit") || p.name.ends_with("units");
      if (p.type != ParamType::kString || !named_unit) continue;
      if (const auto text = params.optional<std::string>(p.name))
        note_unknown_units(node.where, node.name + "." + p.name, *text);
    }
  }

  SourceLocation binding_where(int binding) const {
    const auto index = static_cast<std::size_t>(binding);
    return index < network_where_.size() ? network_where_[index]
                                         : SourceLocation{graph_.file, 0, 0};
  }

  // "from source.out" or "from the network".
  std::string from(const ResolvedStream& s) const {
    if (!s.producer) return "from the network";
    return "from " + graph_.nodes[s.producer->node].name + "." + s.producer->port;
  }

  std::string hint(const ResolvedStream& s) const {
    return s.unit_hint.empty() ? "" : "; " + s.unit_hint;
  }

  // A received stream's unit is what its binding declares; without one,
  // the first batch's unit is checked against the ports instead.
  void units_of_received_streams() {
    for (auto& [name, s] : graph_.streams) {
      if (s.producer || !s.network_binding) continue;
      const auto& binding = graph_.config.network(*s.network_binding);
      if (binding.unit().empty()) continue;
      s.unit = binding.unit();
      s.unit_hint = "set network." + name + ".unit";
      note_unknown_units(binding_where(*s.network_binding), "network." + name + ".unit", *s.unit);
    }
  }

  void check_inputs(const ResolvedNode& node, const Params& params) {
    const auto& info = node.plugin->info();
    const std::string prefix = "node " + in_quotes(node.name) + ": input ";
    for (const auto& [port_name, stream_name] : node.inputs) {
      const PortSpec* port = find_port(info, port_name, PortDirection::kInput);
      const ResolvedStream& s = graph_.streams.at(stream_name);
      if (!port || !s.unit) continue;
      const std::string& unit = *s.unit;
      const std::string stream = "stream " + in_quotes(stream_name) + " " + from(s) + " ";
      if (const auto refused = unit_not_accepted(unit, port->accepts_units)) {
        add(node.where,
            prefix + in_quotes(port_name) + " expects " +
                describe_unit_classes(port->accepts_units) + " but " + stream + carried(*refused) +
                (split_units(unit).size() > 1 ? " (one of its units '" + unit + "')" : "") +
                hint(s));
        continue;
      }
      if (!port->same_unit_as.empty()) {
        const auto other = node.inputs.find(port->same_unit_as);
        if (other != node.inputs.end()) {
          const ResolvedStream& o = graph_.streams.at(other->second);
          if (o.unit && !same_units(*o.unit, unit)) {
            add(node.where, prefix + in_quotes(port_name) + " must carry the unit of input " +
                                in_quotes(port->same_unit_as) + " (stream " +
                                in_quotes(other->second) + " " + carried(*o.unit) + ") but " +
                                stream + carried(unit) + "; bring both to one unit upstream" +
                                (s.unit_hint.empty() ? ""
                                                     : ", or correct " + s.unit_hint.substr(4) +
                                                           " if it is mislabelled"));
            continue;
          }
        }
      }
      if (!port->converts_to.empty()) check_conversion(node, params, *port, s, stream);
    }
  }

  // A node that works in a unit it names converts the stream into it: the
  // stream needs a unit of the same class.
  void check_conversion(const ResolvedNode& node, const Params& params, const PortSpec& port,
                        const ResolvedStream& s, const std::string& stream) {
    const auto target = params.get<std::string>(port.converts_to);
    if (target.empty()) return;
    const std::string prefix = "node " + in_quotes(node.name) + ": input " + in_quotes(port.name) +
                               " is converted to " + in_quotes(target) + " (" + node.name + "." +
                               port.converts_to + ")";
    const UnitClass target_class = parse_unit(target).unit_class;
    if (target_class != UnitClass::kAcceleration && target_class != UnitClass::kAngularRate) {
      add(node.where, prefix + ", which is not " +
                          describe_unit_classes(kAccelerationUnits | kAngularRateUnits));
      return;
    }
    for (const auto& unit :
         split_units(*s.unit).empty() ? std::vector<std::string>{""} : split_units(*s.unit)) {
      if (unit_conversion(unit, target)) continue;
      add(node.where,
          prefix + " but " + stream + carried(unit) +
              (unit.empty() ? "" : ", not " + describe_unit_classes(unit_bit(target_class))) +
              hint(s));
      return;
    }
  }

  void set_outputs(const ResolvedNode& node, const Params& params) {
    const auto& info = node.plugin->info();
    for (const auto& [port_name, stream_name] : node.outputs) {
      const PortSpec* port = find_port(info, port_name, PortDirection::kOutput);
      if (!port) continue;
      ResolvedStream& s = graph_.streams.at(stream_name);
      switch (port->output_unit) {
        case OutputUnit::kUnknown:
          break;
        case OutputUnit::kFromInput: {
          const auto input = node.inputs.find(port->unit_source);
          if (input == node.inputs.end()) break;
          const ResolvedStream& in = graph_.streams.at(input->second);
          s.unit = in.unit;
          s.unit_hint = in.unit_hint;
          break;
        }
        case OutputUnit::kFromParam: {
          s.unit = params.get<std::string>(port->unit_source);
          const std::string set = node.name + "." + port->unit_source;
          s.unit_hint =
              has_param(info, "scale") ? "set " + node.name + ".scale and " + set : "set " + set;
          break;
        }
        case OutputUnit::kFixed:
          s.unit = port->unit_source;
          break;
        case OutputUnit::kFromPlugin:
          if (info.output_unit) {
            s.unit = info.output_unit(params, port->index, input_units(node));
            s.unit_hint = unit_param_hint(node);
            // A unit derived from the inputs' is changed where they get theirs.
            for (const auto& [in_port, in_stream] : node.inputs) {
              if (s.unit_hint.empty()) s.unit_hint = graph_.streams.at(in_stream).unit_hint;
            }
          }
          break;
      }
    }
  }

  // The units of a node's inputs by input index, empty where unknown.
  std::vector<std::optional<std::string>> input_units(const ResolvedNode& node) const {
    std::vector<std::optional<std::string>> out;
    for (const auto& port : node.plugin->info().ports) {
      if (port.direction != PortDirection::kInput) continue;
      if (out.size() <= port.index) out.resize(port.index + 1);
      const auto wired = node.inputs.find(port.name);
      if (wired != node.inputs.end()) out[port.index] = graph_.streams.at(wired->second).unit;
    }
    return out;
  }

  // "set imu.unit or imu.gyro_unit": the parameters a plugin that computes
  // its unit takes it from, or "" when the unit is the inputs'.
  static std::string unit_param_hint(const ResolvedNode& node) {
    std::string names;
    for (const auto& p : node.plugin->info().params) {
      if (p.type != ParamType::kString || p.name.size() < 4 ||
          p.name.compare(p.name.size() - 4, 4, "unit") != 0) {
        continue;
      }
      names += (names.empty() ? "set " : " or ") + node.name + "." + p.name;
    }
    return names;
  }

  // A sent stream whose binding declares a unit carries that unit.
  void check_sent_streams() {
    for (const auto& [name, s] : graph_.streams) {
      if (!s.producer || !s.network_binding || !s.unit) continue;
      const auto& binding = graph_.config.network(*s.network_binding);
      if (binding.unit().empty() || same_units(binding.unit(), *s.unit)) continue;
      add(binding_where(*s.network_binding),
          "network binding of stream " + in_quotes(name) + " declares unit " +
              in_quotes(binding.unit()) + " but stream " + in_quotes(name) + " " + from(s) + " " +
              carried(*s.unit) + "; convert it upstream, or correct network." + name + ".unit" +
              (s.unit_hint.empty() ? "" : " or " + s.unit_hint.substr(4)) +
              " if one of them is mislabelled");
    }
  }

  ResolvedGraph& graph_;
  const std::vector<SourceLocation>& network_where_;
  std::vector<std::string> problems_;
};

}  // namespace

std::vector<std::string> resolve_stream_units(ResolvedGraph& graph,
                                              const std::vector<SourceLocation>& network_where) {
  return UnitResolver(graph, network_where).run();
}

}  // namespace driftflow
