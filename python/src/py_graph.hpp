#pragma once
// The graph the Python package holds: parsed from a file or text, or built
// node by node in code, and resolved against the registry when validated
// or run.
#include <google/protobuf/text_format.h>

#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "graph/file_uses.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace driftflow::python {

// A graph as text or a file, plus nodes added in code: what validate() and
// run() resolve. Nodes added in code have no source line; their messages
// start with the graph's name.
class PyGraph {
 public:
  static PyGraph load(const std::string& path) { return PyGraph(parse_graph_file(path)); }
  static PyGraph parse(const std::string& text, const std::string& name) {
    return PyGraph(parse_graph_text(text, name));
  }
  explicit PyGraph(const std::string& name) {
    parsed_.file = name;
    parsed_.config.set_name(name);
  }

  void add_node(const std::string& name, const std::string& plugin,
                const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
                const std::vector<std::pair<std::string, std::string>>& params) {
    auto* node = parsed_.config.add_node();
    node->set_name(name);
    node->set_plugin(plugin);
    ParsedNode where;
    where.where = SourceLocation{parsed_.file, 0, 0};
    for (const auto& s : inputs) {
      node->add_input_stream(s);
      where.input_where.push_back(where.where);
    }
    for (const auto& s : outputs) {
      node->add_output_stream(s);
      where.output_where.push_back(where.where);
    }
    for (const auto& [key, value] : params) {
      auto* p = node->add_param();
      p->set_key(key);
      p->set_value(value);
      where.param_where[key] = where.where;
    }
    parsed_.nodes.push_back(std::move(where));
  }

  void set(const std::string& assignment) { apply_override(parsed_, assignment); }

  std::string to_pbtxt() const {
    std::string text;
    google::protobuf::TextFormat::PrintToString(parsed_.config, &text);
    return text;
  }

  std::string name() const {
    return parsed_.config.name().empty() ? "graph" : parsed_.config.name();
  }

  // (name, plugin, params) of every node, for the Python side to find the
  // array nodes it feeds or collects.
  std::vector<std::tuple<std::string, std::string, std::map<std::string, std::string>>> nodes()
      const {
    std::vector<std::tuple<std::string, std::string, std::map<std::string, std::string>>> out;
    for (const auto& n : parsed_.config.node()) {
      std::map<std::string, std::string> params;
      for (const auto& p : n.param()) params[p.key()] = p.value();
      out.emplace_back(n.name(), n.plugin(), std::move(params));
    }
    return out;
  }

  // `run_overrides` (the keys of one run's array nodes) apply to a copy:
  // the graph itself stays as the program built it.
  ResolvedGraph resolve(const Registry& registry, const std::filesystem::path& out_dir,
                        const std::vector<std::string>& run_overrides = {}) const {
    ParsedGraph parsed = parsed_;
    for (const auto& assignment : run_overrides) apply_override(parsed, assignment);
    ResolvedGraph graph = resolve_graph(parsed, registry);
    const auto conflicts = file_use_conflicts(graph, out_dir);
    if (!conflicts.empty()) {
      std::string text;
      for (const auto& line : conflicts) text += (text.empty() ? "" : "\n") + line;
      throw GraphError(text);
    }
    return graph;
  }

 private:
  explicit PyGraph(ParsedGraph parsed) : parsed_(std::move(parsed)) {}
  ParsedGraph parsed_;
};

// The registry with the program's plugin folders searched first.
inline Registry registry_for(const std::vector<std::string>& plugin_path) {
  return Registry(std::vector<std::filesystem::path>(plugin_path.begin(), plugin_path.end()));
}

inline std::filesystem::path out_dir_for(const PyGraph& g, const std::string& out) {
  return out.empty() ? std::filesystem::path("out") / g.name() : std::filesystem::path(out);
}

}  // namespace driftflow::python
