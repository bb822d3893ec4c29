#include "driftflow/description.hpp"

#include <string>

namespace driftflow {

NodeRole PluginInfo::role() const {
  bool inputs = false;
  bool outputs = false;
  for (const auto& p : ports) {
    (p.direction == PortDirection::kInput ? inputs : outputs) = true;
  }
  if (!inputs) return NodeRole::kSource;
  return outputs ? NodeRole::kFilter : NodeRole::kSink;
}

std::string port_problem(const PluginInfo& info) {
  PortIndex next_input = 0;
  PortIndex next_output = 0;
  for (std::size_t i = 0; i < info.ports.size(); ++i) {
    const auto& p = info.ports[i];
    PortIndex& next = p.direction == PortDirection::kInput ? next_input : next_output;
    const char* direction = p.direction == PortDirection::kInput ? "input" : "output";
    if (p.index != next) {
      return std::string(direction) + " '" + p.name + "' has index " + std::to_string(p.index) +
             ", but it is the " + direction + " number " + std::to_string(next) +
             " in the list (declare Input/Output handles with their position)";
    }
    ++next;
    for (std::size_t j = 0; j < i; ++j) {
      if (info.ports[j].name == p.name && info.ports[j].direction == p.direction) {
        return std::string("two ") + direction + "s named '" + p.name + "'";
      }
    }
  }
  return {};
}

const char* to_string(NodeRole role) {
  switch (role) {
    case NodeRole::kSource:
      return "source";
    case NodeRole::kFilter:
      return "filter";
    case NodeRole::kSink:
      return "sink";
  }
  return "?";
}

const char* to_string(MessageKind kind) {
  switch (kind) {
    case MessageKind::kBatch:
      return "Batch";
    case MessageKind::kModel:
      return "ModelUpdate";
  }
  return "?";
}

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kBool:
      return "bool";
    case ParamType::kDoubleList:
      return "list<double>";
  }
  return "?";
}

}  // namespace driftflow
