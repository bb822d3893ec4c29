#include "driftflow/description.hpp"

namespace driftflow {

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
