// Text-format parsing of graph files, keeping the location of every field.
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "graph/graph_model.hpp"

namespace driftflow {
namespace {

namespace pb = google::protobuf;

class CollectFirstError : public pb::io::ErrorCollector {
 public:
  explicit CollectFirstError(std::string file) : file_(std::move(file)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (!first_.empty()) return;
    first_ = file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) +
             ": syntax error: " + message;
    // Protobuf names the token it got; at the end of the text there is none.
    constexpr std::string_view kGot = "got: ";
    if (message.size() >= kGot.size() &&
        message.compare(message.size() - kGot.size(), kGot.size(), kGot) == 0) {
      first_ += "the end of the file (a '{' not closed?)";
    }
  }
  const std::string& first() const { return first_; }

 private:
  std::string file_;
  std::string first_;
};

SourceLocation location(const std::string& file, const pb::TextFormat::ParseInfoTree* tree,
                        const pb::FieldDescriptor* field, int index) {
  SourceLocation where{file, 0, 0};
  if (tree == nullptr) return where;
  const auto loc = tree->GetLocation(field, index);
  if (loc.line >= 0) {
    where.line = loc.line + 1;
    where.column = loc.column + 1;
  }
  return where;
}

}  // namespace

std::string SourceLocation::prefix() const {
  if (line <= 0) return file.empty() ? "" : file + ": ";
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

ParsedGraph parse_graph_text(const std::string& text, const std::string& display_name) {
  ParsedGraph parsed;
  parsed.file = display_name;
  pb::TextFormat::Parser parser;
  CollectFirstError errors(display_name);
  pb::TextFormat::ParseInfoTree tree;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(text, &parsed.config)) {
    throw GraphError(errors.first().empty() ? display_name + ": cannot parse graph"
                                            : errors.first());
  }
  const auto* graph_desc = graph::Graph::descriptor();
  const auto* node_field = graph_desc->FindFieldByName("node");
  const auto* node_desc = graph::Node::descriptor();
  const auto* param_field = node_desc->FindFieldByName("param");
  const auto* input_field = node_desc->FindFieldByName("input_stream");
  const auto* output_field = node_desc->FindFieldByName("output_stream");
  for (int i = 0; i < parsed.config.node_size(); ++i) {
    ParsedNode node;
    node.where = location(display_name, &tree, node_field, i);
    const auto* node_tree = tree.GetTreeForNested(node_field, i);
    const auto& config = parsed.config.node(i);
    for (int p = 0; p < config.param_size(); ++p) {
      node.param_where.emplace(config.param(p).key(),
                               location(display_name, node_tree, param_field, p));
    }
    for (int s = 0; s < config.input_stream_size(); ++s) {
      node.input_where.push_back(location(display_name, node_tree, input_field, s));
    }
    for (int s = 0; s < config.output_stream_size(); ++s) {
      node.output_where.push_back(location(display_name, node_tree, output_field, s));
    }
    parsed.nodes.push_back(std::move(node));
  }
  if (parsed.config.has_checkpoint()) {
    parsed.checkpoint_where =
        location(display_name, &tree, graph_desc->FindFieldByName("checkpoint"), -1);
  }
  const auto* network_field = graph_desc->FindFieldByName("network");
  for (int i = 0; i < parsed.config.network_size(); ++i) {
    parsed.network_where.push_back(location(display_name, &tree, network_field, i));
  }
  return parsed;
}

ParsedGraph parse_graph_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw GraphError(path + ": is a folder, not a graph file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GraphError(path + ": cannot open graph file");
  std::ostringstream text;
  text << in.rdbuf();
  ParsedGraph parsed = parse_graph_text(text.str(), path);
  parsed.from_file = true;
  return parsed;
}

namespace {

// "network.STREAM.FIELD=VALUE": one field of a stream's binding, parsed as
// the graph file would (text format), so one graph file serves many hosts.
void apply_network_override(ParsedGraph& graph, const std::string& assignment) {
  const std::string where = "--set " + assignment;
  const auto eq = assignment.find('=');
  const auto field_dot = assignment.rfind('.', eq);
  const std::string prefix = "network.";
  if (eq == std::string::npos || field_dot == std::string::npos || field_dot < prefix.size()) {
    throw GraphError(where + ": expected network.STREAM.FIELD=VALUE");
  }
  const std::string stream = assignment.substr(prefix.size(), field_dot - prefix.size());
  const std::string field_name = assignment.substr(field_dot + 1, eq - field_dot - 1);
  const std::string value = assignment.substr(eq + 1);
  graph::StreamBinding* binding = nullptr;
  std::string streams;
  for (auto& b : *graph.config.mutable_network()) {
    if (b.stream() == stream) binding = &b;
    streams += (streams.empty() ? "" : ", ") + b.stream();
  }
  if (binding == nullptr) {
    throw GraphError(where + ": no network binding of stream '" + stream + "' in the graph" +
                     (streams.empty() ? "" : " (bound: " + streams + ")"));
  }
  const auto* field = graph::StreamBinding::descriptor()->FindFieldByName(field_name);
  if (field == nullptr || field_name == "stream") {
    throw GraphError(where + ": a network binding has no field '" + field_name +
                     "' (see docs/network.md)");
  }
  if (field->type() == pb::FieldDescriptor::TYPE_STRING) {  // taken as it is, not quoted
    const auto* reflection = binding->GetReflection();
    if (field->is_repeated()) {
      reflection->AddString(binding, field, value);
    } else {
      reflection->SetString(binding, field, value);
    }
    return;
  }
  pb::TextFormat::Parser parser;
  CollectFirstError errors(where);  // keeps protobuf from logging; our message says it
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFieldValueFromString(value, field, binding)) {
    throw GraphError(where + ": '" + value + "' is not a valid " + field_name + " (" +
                     field->type_name() + ")");
  }
}

}  // namespace

void apply_override(ParsedGraph& graph, const std::string& assignment) {
  if (assignment.rfind("network.", 0) == 0) {
    bool node_named_network = false;
    for (const auto& node : graph.config.node()) node_named_network |= node.name() == "network";
    if (!node_named_network) return apply_network_override(graph, assignment);
  }
  // The last '.' before '=': a node name may have dots (a.b), a parameter
  // name has none.
  const auto eq = assignment.find('=');
  const auto dot = eq == std::string::npos ? assignment.rfind('.') : assignment.rfind('.', eq);
  if (dot == std::string::npos || eq == std::string::npos || dot > eq || dot == 0 ||
      eq == dot + 1) {
    throw GraphError("--set " + assignment + ": expected NODE.PARAM=VALUE");
  }
  const std::string node_name = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string value = assignment.substr(eq + 1);
  for (int i = 0; i < graph.config.node_size(); ++i) {
    auto* node = graph.config.mutable_node(i);
    if (node->name() != node_name) continue;
    graph.nodes[static_cast<std::size_t>(i)].param_where[key] =
        SourceLocation{"--set " + assignment, 0, 0};
    for (auto& param : *node->mutable_param()) {
      if (param.key() == key) {
        param.set_value(value);
        return;
      }
    }
    auto* param = node->add_param();
    param->set_key(key);
    param->set_value(value);
    return;
  }
  std::string names;
  for (const auto& node : graph.config.node()) names += (names.empty() ? "" : ", ") + node.name();
  throw GraphError("--set " + assignment + ": no node named '" + node_name +
                   "' in the graph (nodes: " + names + ")");
}

}  // namespace driftflow
