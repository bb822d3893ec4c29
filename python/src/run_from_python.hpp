#pragma once
// A graph run from Python: the arrays its array_source nodes stream, the
// functions its array_sink nodes call per batch, the streams they gather,
// and Ctrl-C, around session/'s run_and_publish.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <map>
#include <string>
#include <vector>

#include "py_graph.hpp"

namespace driftflow::python {

struct PythonRun {
  std::string out;
  std::vector<std::string> plugin_path;
  std::vector<std::string> overrides;      // as the program gave them, for run.json
  std::vector<std::string> run_overrides;  // this run's keys, on a copy of the graph
  std::map<std::string, pybind11::array_t<double, pybind11::array::c_style>> arrays;  // by key
  std::map<std::string, pybind11::function> callbacks;                                // by key
  std::vector<std::string> sink_keys;
  bool quiet = false;
};

// Runs the graph on a thread of its own with the GIL released. The calling
// thread calls the batch callbacks (so a plot's GUI runs where it must, on
// the thread that called run()) and checks for Ctrl-C every 50 ms: a
// KeyboardInterrupt stops the sources, the graph drains and publishes as
// partial, and the result says `interrupted`. Every array offered and
// every stream gathered is taken out of the exchange before this returns,
// also when it throws.
pybind11::dict run_from_python(const PyGraph& graph, const PythonRun& run);

}  // namespace driftflow::python
