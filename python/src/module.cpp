// _driftflow: the C++ side of the `driftflow` Python package. It binds
// what the command line uses (the registry, graph files, validation, a run
// published as a whole) and the array exchange that feeds numpy arrays into
// array_source nodes and brings array_sink streams back. The Python side
// (driftflow/__init__.py) builds the friendly API on top.
#include <google/protobuf/text_format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <mutex>
#include <thread>

#include "driftflow/abi.hpp"
#include "driftflow/array_exchange.hpp"
#include "graph/file_uses.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"
#include "session/graph_run.hpp"

namespace py = pybind11;

namespace driftflow::python {
namespace {

Registry registry_for(const std::vector<std::string>& plugin_path) {
  return Registry(std::vector<std::filesystem::path>(plugin_path.begin(), plugin_path.end()));
}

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

  ResolvedGraph resolve(const Registry& registry, const std::filesystem::path& out_dir) const {
    ResolvedGraph graph = resolve_graph(parsed_, registry);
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

std::filesystem::path out_dir_for(const PyGraph& g, const std::string& out) {
  return out.empty() ? std::filesystem::path("out") / g.name() : std::filesystem::path(out);
}

// Runs on a thread of its own while this one, holding the GIL only
// briefly, checks for Ctrl-C every 50 ms: a KeyboardInterrupt stops the
// sources (the graph drains and publishes, as after SIGINT on the command
// line) and run() returns the partial results instead of raising.
py::dict run_graph_py(const PyGraph& g, const std::string& out,
                      const std::vector<std::string>& plugin_path,
                      const std::vector<std::string>& overrides, bool quiet) {
  const Registry registry = registry_for(plugin_path);
  const auto out_dir = out_dir_for(g, out);
  const ResolvedGraph graph = g.resolve(registry, out_dir);
  std::atomic<int> stop{0};
  GraphRunOptions options;
  options.out_dir = out_dir;
  options.overrides = overrides;
  options.stop_signal = &stop;
  if (quiet) options.log = [](const std::string&) {};
  GraphRunOutcome outcome;
  std::exception_ptr failure;
  bool interrupted = false;
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  {
    py::gil_scoped_release release;
    std::thread runner([&] {
      try {
        outcome = run_and_publish(graph, options);
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard lock(mutex);
      done = true;
      finished.notify_one();
    });
    std::unique_lock lock(mutex);
    while (!finished.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) {
          // KeyboardInterrupt (or another handler raising): stop and drain.
          PyErr_Clear();
          interrupted = true;
          stop.store(SIGINT);
        }
      }
      lock.lock();
    }
    lock.unlock();
    runner.join();
  }
  if (failure) std::rethrow_exception(failure);
  py::dict r;
  r["exit_code"] = outcome.exit_code;
  r["error"] = outcome.run.error;
  r["folder_error"] = outcome.folder_error;
  r["partial"] = outcome.run.partial;
  r["interrupted"] = interrupted;
  r["out"] = out_dir.string();
  return r;
}

// The numpy array is kept (not copied) until the source has read it; the
// reference is dropped with the GIL held.
void offer_array(const std::string& key, py::array_t<double, py::array::c_style> array) {
  if (array.ndim() != 1 && array.ndim() != 2) {
    throw std::invalid_argument(
        "an array_source takes a 1-D array (one channel) or a 2-D array "
        "(samples x channels), got " +
        std::to_string(array.ndim()) + " dimensions");
  }
  arrays::SourceArray a;
  a.samples = static_cast<std::size_t>(array.shape(0));
  a.channels = array.ndim() == 2 ? static_cast<std::uint32_t>(array.shape(1)) : 1u;
  if (a.channels == 0) throw std::invalid_argument("an array_source needs at least one channel");
  a.values = array.data();
  auto* held = new py::object(array);
  a.owner = std::shared_ptr<const void>(held, [](const void* p) {
    py::gil_scoped_acquire acquire;
    delete static_cast<const py::object*>(p);
  });
  arrays::offer(key, std::move(a));
}

// A vector handed to numpy without a copy: the capsule owns it.
template <class T>
py::array_t<T> as_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free);
}

py::object collect_stream(const std::string& key) {
  auto stream = arrays::collect(key);
  if (!stream) return py::none();
  const auto samples = static_cast<py::ssize_t>(stream->index.size());
  py::dict d;
  d["values"] =
      as_numpy(std::move(stream->values), {samples, static_cast<py::ssize_t>(stream->channels)});
  d["index"] = as_numpy(std::move(stream->index), {samples});
  d["time_s"] = as_numpy(std::move(stream->time_s), {samples});
  d["unit"] = stream->unit;
  d["label"] = stream->label;
  d["sample_rate_hz"] = stream->sample_rate_hz;
  return d;
}

// The Python function sees each batch as a dict with a numpy copy of its
// values (the batch itself is gone once the call returns).
void set_batch_callback(const std::string& key, py::function f) {
  // Released with the GIL held, on whichever thread drops the last copy.
  std::shared_ptr<py::function> held(new py::function(std::move(f)), [](py::function* p) {
    py::gil_scoped_acquire acquire;
    delete p;
  });
  arrays::set_callback(key, [held](const Batch& batch) {
    py::gil_scoped_acquire acquire;
    const auto v = batch.values();
    py::array_t<double> values(
        {static_cast<py::ssize_t>(batch.samples()), static_cast<py::ssize_t>(batch.channels())});
    std::copy(v.begin(), v.end(), values.mutable_data());
    py::dict d;
    d["values"] = values;
    d["first_index"] = batch.first_index();
    d["sample_rate_hz"] = batch.sample_rate_hz();
    d["unit"] = batch.unit();
    d["label"] = batch.label();
    try {
      (*held)(d);
    } catch (py::error_already_set& e) {
      // The Python error ends here, with the GIL held; the graph stops
      // with its text, naming the node, and run() raises RunError.
      throw std::runtime_error("the Python callback raised " + std::string(e.what()));
    }
  });
}

void remove_batch_callback(const std::string& key) {
  // The function is released with the GIL held.
  arrays::remove_callback(key);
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
      .def("run", &run_graph_py);
  m.def("offer_array", &offer_array);
  m.def("discard_array", [](const std::string& key) { arrays::take(key); });
  m.def("collect_stream", &collect_stream);
  m.def("set_batch_callback", &set_batch_callback);
  m.def("remove_batch_callback", &remove_batch_callback);
}
