"""driftflow from Python: author, validate and run dataflow graphs, with numpy in and out.

    import driftflow
    g = driftflow.Graph.load("graphs/static_drift.pbtxt", set={"source.path": "x.csv"})
    results = g.run(out="out/x")
    results.json["allan.json"]["streams"][0]["bias_instability"]["mg"]

A graph built in code is the same graph as its pbtxt twin:

    g = driftflow.Graph("chain")
    g.add_node("source", "array_source", outputs={"out": "raw"}, array=samples,
               sample_rate_hz=100, unit="m/s^2")
    g.add_node("kalman", "ar_kalman", inputs={"in": "raw"}, outputs={"out": "filtered"}, phi=0.95)
    g.add_node("sink", "array_sink", inputs={"in": "filtered"})
    filtered = g.run(out="out/chain").streams["sink"].values

run() releases the GIL while the graph runs; Ctrl-C stops the sources, the
graph drains, and run() returns what was published, marked partial.
"""

import errno
import itertools
import json
import os
import types

from . import _driftflow as _core

__all__ = ["GraphError", "RunError", "Graph", "Results", "Stream", "plugins", "describe"]

#: A graph that cannot run as written; the message has one line per problem,
#: "file:line:col: node 'x': ...", as `driftflow validate` prints them.
GraphError = _core.GraphError


class RunError(RuntimeError):
    """The graph failed while running (the message names the node), or its
    output folder could not be used. `results` holds what the run left."""

    def __init__(self, message, results=None):
        super().__init__(message)
        self.results = results


def _plugin_path(plugin_path):
    if plugin_path is None:
        return []
    if isinstance(plugin_path, (str, os.PathLike)):
        return [os.fspath(plugin_path)]
    return [os.fspath(p) for p in plugin_path]


def _namespace(d):
    return types.SimpleNamespace(**d)


def plugins(plugin_path=None):
    """The plugins `driftflow plugins` lists: name, version, role, summary, file."""
    return [_namespace(p) for p in _core.plugins(_plugin_path(plugin_path))]


def describe(name, plugin_path=None):
    """One plugin as `driftflow plugins NAME` shows it: its ports and parameters."""
    d = _core.describe(name, _plugin_path(plugin_path))
    d["ports"] = [_namespace(p) for p in d["ports"]]
    d["params"] = [_namespace(p) for p in d["params"]]
    return _namespace(d)


def _param_text(value):
    """A parameter value as graph files write it."""
    if type(value).__module__ == "numpy" and hasattr(value, "item"):
        value = value.item()  # a numpy scalar: np.float64(0.95) -> 0.95
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(_param_text(v) for v in value)
    return str(value)


def _wiring(ports):
    if ports is None:
        return []
    if isinstance(ports, str):
        return [ports]
    return [f"{port}:{stream}" for port, stream in ports.items()]


class Stream:
    """A stream an array_sink gathered: values (samples x channels), index and
    time_s per sample, unit, label and sample rate."""

    def __init__(self, d):
        self.values = d["values"]
        self.index = d["index"]
        self.time_s = d["time_s"]
        self.unit = d["unit"]
        self.label = d["label"]
        self.sample_rate_hz = d["sample_rate_hz"]

    def __repr__(self):
        return (f"Stream({self.values.shape[0]} samples x {self.values.shape[1]} channels, "
                f"unit {self.unit!r})")


class Results:
    """What a run published: its run.json (`run`), every JSON result by file
    name (`json`), every array_sink's stream by node name (`streams`)."""

    def __init__(self, out, outcome, streams):
        self.out = out
        self.exit_code = outcome["exit_code"]
        self.error = outcome["callback_error"] or outcome["error"] or outcome["folder_error"]
        self.interrupted = outcome["interrupted"]
        self.streams = streams
        self.json = {}
        self.run = {}
        manifest = os.path.join(out, "run.json")
        if os.path.exists(manifest):
            with open(manifest, encoding="utf-8") as f:
                self.run = json.load(f)
            for entry in self.run.get("files", []):
                name = entry["path"]
                if name.endswith(".json"):
                    with open(os.path.join(out, name), encoding="utf-8") as f:
                        self.json[name] = json.load(f)
        self.status = self.run.get("status", "failed" if self.exit_code == 1 else "")
        self.partial = self.run.get("partial", outcome["partial"])

    def __repr__(self):
        return f"Results({self.status}, out={self.out!r}, json={sorted(self.json)}, streams={sorted(self.streams)})"


_run_ids = itertools.count()


class Graph:
    """A processing graph: loaded from a .pbtxt file, parsed from text, or built
    in code with add_node(); validate(), to_pbtxt(), to_dot() and run() it."""

    def __init__(self, name="graph", _core_graph=None):
        self._g = _core_graph if _core_graph is not None else _core.Graph(name)
        self._arrays = {}
        self._callbacks = {}
        self._overrides = []

    @classmethod
    def load(cls, path, set=None):
        """The graph file at `path`, with `set` overrides ({"NODE.PARAM": value}
        or "NODE.PARAM=VALUE" strings) applied as --set applies them."""
        path = os.fspath(path)
        if not os.path.isfile(path):
            raise FileNotFoundError(errno.ENOENT, "no graph file", path)
        g = cls(_core_graph=_core.Graph.load(path))
        g.set(set)
        return g

    @classmethod
    def parse(cls, text, name="graph.pbtxt"):
        """A graph from pbtxt text; `name` stands for the file in messages."""
        return cls(_core_graph=_core.Graph.parse(text, name))

    @property
    def name(self):
        return self._g.name()

    def set(self, overrides):
        """Applies overrides: a dict {"NODE.PARAM": value, "network.STREAM.FIELD": value}
        or a list of "KEY=VALUE" strings."""
        if not overrides:
            return self
        if isinstance(overrides, str):
            overrides = [overrides]
        items = overrides.items() if isinstance(overrides, dict) else (
            o.split("=", 1) for o in overrides)
        for key, value in items:
            assignment = f"{key}={_param_text(value)}"
            self._g.set(assignment)
            self._overrides.append(assignment)
        return self

    def add_node(self, name, plugin, inputs=None, outputs=None, **params):
        """Adds a node. `inputs` and `outputs` map port to stream ({"in": "raw"}),
        or name the stream of a plugin's only port ("raw"). Parameters are given
        as keywords; an `array` keyword (numpy) feeds an array_source, a
        `callback` keyword is called with every batch an array_sink receives."""
        array = params.pop("array", None)
        callback = params.pop("callback", None)
        self._g.add_node(name, plugin, _wiring(inputs), _wiring(outputs),
                         [(k, _param_text(v)) for k, v in params.items()])
        if array is not None:
            self.feed(name, array)
        if callback is not None:
            self.on_batch(name, callback)
        return self

    def feed(self, node, array):
        """The numpy array (samples, or samples x channels) array_source `node`
        streams: read in place when it is C-contiguous float64, else converted
        once here (integers only where float64 holds them exactly)."""
        import numpy as np  # here, not at import: a graph without arrays never needs it

        a = np.asarray(array)
        if a.dtype.kind not in "biuf":
            raise TypeError(f"feed({node!r}): an array of numbers, got dtype {a.dtype}")
        if a.ndim not in (1, 2):
            raise ValueError(f"feed({node!r}): a 1-D array (one channel) or a 2-D array "
                             f"(samples x channels), got {a.ndim} dimensions")
        if a.ndim == 2 and a.shape[1] == 0:
            raise ValueError(f"feed({node!r}): the array has no channels")
        if a.dtype.kind in "iu" and a.size and np.abs(a).max() > 2**53:
            raise ValueError(f"feed({node!r}): integers beyond 2^53 are not exact in float64")
        self._arrays[node] = np.ascontiguousarray(a, dtype=np.float64)
        return self

    def on_batch(self, node, callback):
        """Calls callback(batch) for every batch array_sink `node` receives, on
        the thread that called run() (so a plot can draw): batch is a dict with
        values (numpy), first_index, first_time_s, sample_rate_hz, unit, label.
        A callback that raises stops the graph; run() raises RunError."""
        if not callable(callback):
            raise TypeError(f"on_batch({node!r}): the callback must be callable")
        self._callbacks[node] = callback
        return self

    def nodes(self):
        """(name, plugin, params) of every node."""
        return self._g.nodes()

    def validate(self, plugin_path=None, out=None):
        """Raises GraphError with every problem, as `driftflow validate` prints
        them; returns the number of nodes."""
        return self._g.validate(_plugin_path(plugin_path), os.fspath(out or ""))

    def to_pbtxt(self):
        return self._g.to_pbtxt()

    def to_dot(self, plugin_path=None):
        return self._g.to_dot(_plugin_path(plugin_path))

    def run(self, out=None, plugin_path=None, quiet=False):
        """Validates and runs the graph, publishing its results into `out`
        (default out/<graph name>) as `driftflow run` does. Returns Results;
        raises GraphError before anything runs, RunError when the graph fails.
        Ctrl-C stops it cleanly: the partial results come back, marked so."""
        plugins = {name: plugin for name, plugin, _ in self._g.nodes()}
        for what, nodes, plugin in (("feed", self._arrays, "array_source"),
                                    ("on_batch", self._callbacks, "array_sink")):
            for node in nodes:
                if plugins.get(node) != plugin:
                    raise ValueError(f"{what}({node!r}): the graph has no {plugin} node named "
                                     f"{node!r}")
        # Keys name this run's arrays and streams in the exchange; they go on
        # a copy of the graph, so the graph stays as it was built.
        run_id = f"py{os.getpid()}-{next(_run_ids)}"
        run_overrides, arrays, callbacks, sinks = [], {}, {}, {}
        for node, plugin in plugins.items():
            key = f"{run_id}:{node}"
            if plugin == "array_source" and node in self._arrays:
                run_overrides.append(f"{node}.key={key}")
                arrays[key] = self._arrays[node]
            elif plugin == "array_sink":
                run_overrides.append(f"{node}.key={key}")
                sinks[node] = key
                if node in self._callbacks:
                    callbacks[key] = self._callbacks[node]
        outcome = self._g.run(os.fspath(out or ""), _plugin_path(plugin_path), self._overrides,
                              run_overrides, arrays, callbacks, list(sinks.values()), quiet)
        streams = {node: Stream(outcome["streams"][key])
                   for node, key in sinks.items() if key in outcome["streams"]}
        results = Results(outcome["out"], outcome, streams)
        if outcome["callback_error"]:
            node = next(n for n, k in sinks.items() if k == outcome["callback_key"])
            raise RunError(f"node {node!r}: its batch callback raised {outcome['callback_error']}; "
                           "the graph was stopped", results) from outcome["callback_exception"]
        if outcome["exit_code"] in (1, 2):
            raise RunError(results.error, results)
        return results
