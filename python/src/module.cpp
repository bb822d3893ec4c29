// _driftflow: the C++ side of the `driftflow` Python package. It binds
// what the command line uses (the registry, graph files, validation, a run
// published as a whole) and the array exchange that feeds numpy arrays into
// array_source nodes and brings array_sink streams back. The Python side
// (driftflow/__init__.py) builds the friendly API on top.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "driftflow/abi.hpp"
#include "py_graph.hpp"
#include "run_from_python.hpp"
#include "session/graph_run.hpp"

namespace py = pybind11;

namespace driftflow::python {
namespace {

const char* direction_name(PortDirection d) {
  return d == PortDirection::kInput ? "input" : "output";
}

py::dict plugin_summary(const LoadedPlugin& plugin) {
  const auto& info = plugin.info();
  py::dict d;
  d["name"] = info.name;
  d["version"] = info.version;
  d["role"] = to_string(info.role());
  d["summary"] = info.summary;
  d["file"] = plugin.file().string();
  return d;
}

py::dict plugin_description(const LoadedPlugin& plugin) {
  const auto& info = plugin.info();
  py::dict d = plugin_summary(plugin);
  d["description"] = info.description;
  py::list ports;
  for (const auto& p : info.ports) {
    py::dict port;
    port["name"] = p.name;
    port["direction"] = direction_name(p.direction);
    port["kind"] = to_string(p.kind);
    port["optional"] = p.optional;
    port["help"] = p.help;
    ports.append(port);
  }
  d["ports"] = ports;
  py::list params;
  for (const auto& s : info.params) {
    py::dict param;
    param["name"] = s.name;
    param["type"] = to_string(s.type);
    param["default"] = s.default_value;
    param["required"] = s.required;
    param["help"] = s.help;
    param["min"] = s.min ? py::object(py::float_(*s.min)) : py::none();
    param["max"] = s.max ? py::object(py::float_(*s.max)) : py::none();
    param["choices"] = s.choices;
    params.append(param);
  }
  d["params"] = params;
  return d;
}

}  // namespace
}  // namespace driftflow::python

PYBIND11_MODULE(_driftflow, m) {
  using namespace driftflow;
  using namespace driftflow::python;
  m.doc() = "driftflow's C++ engine (use the driftflow package, not this module)";
  m.attr("abi_version") = kAbiVersion;
  py::register_exception<GraphError>(m, "GraphError", PyExc_ValueError);
  m.def("plugins", [](const std::vector<std::string>& plugin_path) {
    py::list out;
    for (const auto& p : registry_for(plugin_path).all()) out.append(plugin_summary(*p));
    return out;
  });
  m.def("describe", [](const std::string& name, const std::vector<std::string>& plugin_path) {
    const Registry registry = registry_for(plugin_path);
    const auto plugin = registry.find(name);
    if (!plugin) {
      std::string close;
      for (const auto& c : registry.close_names(name)) close += (close.empty() ? "" : ", ") + c;
      throw py::key_error("unknown plugin '" + name + "'" +
                          (close.empty() ? "" : " (did you mean " + close + "?)"));
    }
    return plugin_description(*plugin);
  });
  py::class_<PyGraph>(m, "Graph")
      .def(py::init<const std::string&>())
      .def_static("load", &PyGraph::load)
      .def_static("parse", &PyGraph::parse)
      .def("add_node", &PyGraph::add_node)
      .def("set", &PyGraph::set)
      .def("to_pbtxt", &PyGraph::to_pbtxt)
      .def("name", &PyGraph::name)
      .def("nodes", &PyGraph::nodes)
      .def("validate",
           [](const PyGraph& g, const std::vector<std::string>& plugin_path,
              const std::string& out) {
             const auto graph = g.resolve(registry_for(plugin_path), out_dir_for(g, out));
             return graph.nodes.size();
           })
      .def("to_dot",
           [](const PyGraph& g, const std::vector<std::string>& plugin_path) {
             return graph_dot(g.resolve(registry_for(plugin_path), out_dir_for(g, "")));
           })
      .def("run",
           [](const PyGraph& g, const std::string& out, const std::vector<std::string>& plugin_path,
              const std::vector<std::string>& overrides,
              const std::vector<std::string>& run_overrides,
              const std::map<std::string, py::array_t<double, py::array::c_style>>& arrays,
              const std::map<std::string, py::function>& callbacks,
              const std::vector<std::string>& sink_keys, bool quiet) {
             PythonRun run{out,    plugin_path, overrides, run_overrides,
                           arrays, callbacks,   sink_keys, quiet};
             return run_from_python(g, run);
           });
}
