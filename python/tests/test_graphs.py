"""The driftflow Python package against the command line it shares its engine
with: the same plugins, the same validation messages, the same published
results; numpy in and out bit for bit; Ctrl-C during run()."""

import hashlib
import json
import os
import signal
import subprocess
import threading

import numpy as np
import pytest

import driftflow

CLI = os.environ.get("DRIFTFLOW_CLI", "build/bin/driftflow")


def test_plugins_and_describe_say_what_the_command_line_says():
    names = [p.name for p in driftflow.plugins()]
    listed = subprocess.run([CLI, "plugins"], capture_output=True, text=True, check=True).stdout
    for name in names:
        assert name in listed
    for expected in ("ar_kalman", "allan_sink", "array_source", "array_sink", "file_source"):
        assert expected in names
    kalman = driftflow.describe("ar_kalman")
    assert kalman.role == "filter"
    assert [p.name for p in kalman.ports] == ["in", "model", "out", "innovation"]
    phi = next(p for p in kalman.params if p.name == "phi")
    assert phi.type == "list<double>" and phi.min == -10 and phi.max == 10
    with pytest.raises(KeyError, match="unknown plugin 'ar_kalmn' \\(did you mean ar_kalman"):
        driftflow.describe("ar_kalmn")


def test_a_loaded_graph_runs_and_publishes_what_the_cli_publishes(tmp_path):
    g = driftflow.Graph.load("graphs/static_drift.pbtxt")
    assert g.validate() == 6
    results = g.run(out=tmp_path / "py", quiet=True)
    assert results.status == "complete"
    with open("graphs/static_drift.pbtxt", "rb") as f:
        graph_sha = hashlib.sha256(f.read()).hexdigest()
    assert results.run["graph"]["sha256"] == graph_sha
    for name in ("allan.json", "kalman.json", "identify.json", "centering.json"):
        assert results.json[name]["run"]["status"] == "complete"
        assert results.json[name]["run"]["graph_sha256"] == graph_sha
    subprocess.run([CLI, "run", "graphs/static_drift.pbtxt", "--out", str(tmp_path / "cli")],
                   capture_output=True, check=True)
    for name in ("allan.json", "kalman.json", "identify.json"):
        with open(tmp_path / "cli" / name, encoding="utf-8") as f:
            cli = json.load(f)
        ours = dict(results.json[name])
        cli.pop("run")
        ours.pop("run")
        assert ours == cli, name
    assert open(tmp_path / "cli" / "filtered.csv").read() == open(tmp_path / "py" / "filtered.csv").read()


def test_set_overrides_apply_as_on_the_command_line(tmp_path):
    g = driftflow.Graph.load("graphs/passthrough.pbtxt", set={"sink.report_file": "x.csv"})
    results = g.run(out=tmp_path, quiet=True)
    assert [f["path"] for f in results.run["files"]] == ["x.csv"]
    assert results.run["graph"]["overrides"] == ["sink.report_file=x.csv"]


def test_a_graph_built_in_code_equals_its_pbtxt_twin(tmp_path):
    twin = driftflow.Graph.load("graphs/passthrough.pbtxt")
    g = driftflow.Graph("passthrough")
    g.add_node("source", "file_source", outputs="samples", path="data/static_sim_100hz.csv",
               unit="m/s^2")
    g.add_node("sink", "csv_sink", inputs="samples", report_file="passthrough.csv")
    assert g.to_pbtxt() == twin.to_pbtxt()
    assert g.to_dot() == twin.to_dot()
    assert '"source" -> "sink"' in g.to_dot()
    a = g.run(out=tmp_path / "code", quiet=True)
    b = twin.run(out=tmp_path / "file", quiet=True)
    assert open(tmp_path / "code" / "passthrough.csv").read() == open(
        tmp_path / "file" / "passthrough.csv").read()
    assert a.status == b.status == "complete"


def round_trip(array, tmp_path, **source_params):
    g = driftflow.Graph("round_trip")
    g.add_node("source", "array_source", outputs="x", array=array, **source_params)
    g.add_node("sink", "array_sink", inputs="x")
    return g.run(out=tmp_path, quiet=True).streams["sink"]


def test_numpy_round_trip_is_bit_exact_for_a_million_samples_of_three_channels(tmp_path):
    rng = np.random.default_rng(19)
    x = rng.normal(-9.8, 0.01, size=(1_000_000, 3))
    # Values a text round trip would change: -0, the smallest normal and
    # subnormal numbers, the largest finite one.
    x[0] = [-0.0, 2.2250738585072014e-308, 5e-324]
    x[1] = [1.7976931348623157e308, -1e-300, 0.1]
    s = round_trip(x, tmp_path, sample_rate_hz=200, unit="m/s^2", batch_size=1000)
    assert s.values.dtype == np.float64 and s.values.shape == x.shape
    assert s.values.tobytes() == x.tobytes()
    assert np.array_equal(s.index, np.arange(1_000_000, dtype=np.uint64))
    assert s.time_s[1] == 1 / 200 and s.time_s[-1] == pytest.approx(999_999 / 200, abs=1e-9)
    assert s.unit == "m/s^2" and s.sample_rate_hz == 200


def test_a_one_dimensional_array_is_one_channel_and_a_strided_one_is_read_correctly(tmp_path):
    x = np.arange(10.0)
    assert round_trip(x, tmp_path / "a").values[:, 0].tolist() == x.tolist()
    y = np.arange(20.0).reshape(10, 2)[:, ::-1]  # not C-contiguous: copied once on entry
    assert round_trip(y, tmp_path / "b").values.tolist() == y.tolist()


def test_a_callback_sees_every_batch_as_it_arrives(tmp_path):
    seen = []
    g = driftflow.Graph("live")
    g.add_node("source", "array_source", outputs="x", array=np.arange(10_000.0), batch_size=1000)
    g.add_node("sink", "array_sink", inputs="x", keep=False,
               callback=lambda batch: seen.append((batch["first_index"], batch["values"].sum())))
    results = g.run(out=tmp_path, quiet=True)
    assert "sink" not in results.streams
    assert [first for first, _ in seen] == list(range(0, 10_000, 1000))
    assert sum(total for _, total in seen) == np.arange(10_000.0).sum()


BAD_GRAPHS = [
    ('node { name: "s" plugin: "file_sorce" output_stream: "a" }',
     "bad.pbtxt:1:1: node 's': unknown plugin 'file_sorce', did you mean 'file_source'?"),
    ('node { name: "s" plugin: "mems_sim_source" output_stream: "a" param { key: "sampels" value: "3" } }\n'
     'node { name: "n" plugin: "null_sink" input_stream: "a" }',
     "node 's': unknown parameter 'sampels' for plugin mems_sim_source"),
    ('node { name: "n" plugin: "null_sink" input_stream: "nowhere" }',
     "bad.pbtxt:1:1: node 'n': input 'in' reads stream 'nowhere', which no node produces"),
    ('node { name: "s" plugin: "mems_sim_source" output_stream: "a" param { key: "unit" value: "LSB" } }\n'
     'node { name: "allan" plugin: "allan_sink" input_stream: "in:a" }',
     "bad.pbtxt:2:1: node 'allan': input 'in' expects values in a physical unit, not raw counts "
     "(LSB, counts) but stream 'a' from s.out carries 'LSB'"),
    ('node { name: "a" plugin: "centering" input_stream: "y" output_stream: "x" }\n'
     'node { name: "b" plugin: "centering" input_stream: "x" output_stream: "y" }',
     "graph has a cycle through nodes: a, b"),
    ('node { name: "s" plugin: "mems_sim_source" output_stream: "a" param { key: "white_density" value: "abc" } }\n'
     'node { name: "n" plugin: "null_sink" input_stream: "a" }',
     "bad.pbtxt:1:63: node 's': parameter 'white_density' (double): expected double, got 'abc'"),
]


@pytest.mark.parametrize("text, message", BAD_GRAPHS)
def test_a_bad_graph_raises_graph_error_with_the_validators_message(text, message, tmp_path):
    g = driftflow.Graph.parse(text, "bad.pbtxt")
    with pytest.raises(driftflow.GraphError) as error:
        g.validate()
    assert message in str(error.value)
    # Word for word what `driftflow validate` prints for the same file.
    path = tmp_path / "bad.pbtxt"
    path.write_text(text)
    cli = subprocess.run([CLI, "validate", str(path)], capture_output=True, text=True)
    assert cli.returncode == 2
    from_file = driftflow.Graph.load(path)
    with pytest.raises(driftflow.GraphError) as same:
        from_file.validate()
    assert str(same.value) in cli.stderr
    with pytest.raises(driftflow.GraphError):
        g.run(out=tmp_path, quiet=True)
    assert not (tmp_path / "run.json").exists()


def test_a_syntax_error_names_the_line_and_column():
    with pytest.raises(driftflow.GraphError, match='bad.pbtxt:2:5: syntax error: .* no field named "nod"'):
        driftflow.Graph.parse('name: "x"\nnod { }\n', "bad.pbtxt")


def test_an_array_source_nobody_fed_fails_the_run_naming_the_node(tmp_path):
    g = driftflow.Graph("unfed")
    g.add_node("source", "array_source", outputs="x")
    g.add_node("sink", "null_sink", inputs="x")
    with pytest.raises(driftflow.RunError, match="node 'source'.*no array to stream.*Graph.feed"):
        g.run(out=tmp_path, quiet=True)


def run_interrupted(g, out, after_s):
    """g.run() with SIGINT sent to this process after `after_s` seconds."""
    timer = threading.Timer(after_s, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        return g.run(out=out, quiet=True)
    finally:
        timer.cancel()


def test_ctrl_c_during_run_returns_the_partial_results_marked_partial(tmp_path):
    g = driftflow.Graph("long")
    g.add_node("sim", "mems_sim_source", outputs="raw", samples=10**10, batch_size=4096)
    g.add_node("center", "centering", inputs="raw", outputs="centered")
    g.add_node("sink", "null_sink", inputs="centered", quiet=True)
    results = run_interrupted(g, tmp_path, after_s=1.0)
    assert results.interrupted
    assert results.status == "partial"
    assert "simulation stopped after" in results.partial[0]
    assert results.json["centering.json"]["run"]["status"] == "partial"
    # The interpreter is fine afterwards: a second run works.
    assert round_trip(np.ones(5), tmp_path / "after").values.sum() == 5


def test_the_example_reproduces_the_readme_table_and_draws_the_plot(tmp_path):
    pytest.importorskip("matplotlib")
    run = subprocess.run(["/usr/bin/python3" if os.path.exists("/usr/bin/python3") else "python3",
                          "examples/python/study_table.py", str(tmp_path)],
                         capture_output=True, text=True, env=os.environ, check=True)
    # The README's figures for the bundled record (README.md, the table
    # under the quick start): the same graph, so the same numbers.
    assert "| model chosen | AR(1) | AR(1) | AR(1) |" in run.stdout
    assert "| AR(1) coefficient | 0.0316 | 0.0201 | 0.0201 |" in run.stdout
    assert "| zero-bias stability, filtered | 0.0247 mg | 0.1117 mg | 0.0088 mg |" in run.stdout
    assert "| ratio | 12.3 | 1.0 | 12.8 |" in run.stdout
    assert (tmp_path / "allan.png").stat().st_size > 10_000


def test_a_callback_that_raises_stops_the_graph_naming_the_node_and_the_error(tmp_path):
    def broken(batch):
        raise ValueError("plot window closed")

    # More batches than the callback queue holds: the graph waits for the
    # callback, so it is still running when the callback raises.
    g = driftflow.Graph("live")
    g.add_node("source", "array_source", outputs="x", array=np.arange(1_000_000.0), batch_size=100)
    g.add_node("sink", "array_sink", inputs="x", callback=broken)
    with pytest.raises(driftflow.RunError,
                       match="node 'sink': its batch callback raised ValueError: plot window closed; "
                             "the graph was stopped$") as error:
        g.run(out=tmp_path, quiet=True)
    assert isinstance(error.value.__cause__, ValueError)
    assert error.value.results.status == "partial"
    # The same graph object runs again once the callback is fixed.
    g.on_batch("sink", lambda batch: None)
    assert g.run(out=tmp_path, quiet=True).streams["sink"].values.shape == (1_000_000, 1)


def test_a_numpy_graph_validates_and_prints_before_it_runs_and_stays_as_built(tmp_path):
    g = driftflow.Graph("numpy")
    g.add_node("source", "array_source", outputs="x", array=np.zeros(10))
    g.add_node("sink", "array_sink", inputs="x")
    assert g.validate() == 2
    assert '"source" -> "sink"' in g.to_dot()
    before = g.to_pbtxt()
    g.run(out=tmp_path / "a", quiet=True)
    g.run(out=tmp_path / "b", quiet=True)
    assert g.to_pbtxt() == before
    assert "key" not in before


def test_arrays_of_other_layouts_and_types_arrive_as_their_float64_values(tmp_path):
    f32 = np.linspace(-1, 1, 7, dtype=np.float32)
    assert round_trip(f32, tmp_path / "f32").values[:, 0].tolist() == f32.astype(np.float64).tolist()
    ints = np.array([-(2**53), 0, 2**53], dtype=np.int64)
    assert round_trip(ints, tmp_path / "int").values[:, 0].tolist() == [-(2.0**53), 0.0, 2.0**53]
    fortran = np.asfortranarray(np.arange(12.0).reshape(4, 3))
    assert round_trip(fortran, tmp_path / "fortran").values.tolist() == fortran.tolist()
    g = driftflow.Graph("bad")
    g.add_node("source", "array_source", outputs="x")
    with pytest.raises(TypeError, match="an array of numbers, got dtype complex128"):
        g.feed("source", np.ones(3, dtype=complex))
    with pytest.raises(ValueError, match="got 3 dimensions"):
        g.feed("source", np.ones((2, 2, 2)))
    with pytest.raises(ValueError, match="integers beyond 2\\^53"):
        g.feed("source", np.array([2**60]))
    with pytest.raises(ValueError, match="feed\\('sorce'\\): the graph has no array_source node"):
        g.feed("sorce", np.ones(3)).run(out=tmp_path / "typo", quiet=True)


def test_the_callback_runs_on_the_thread_that_called_run(tmp_path):
    threads = set()
    g = driftflow.Graph("thread")
    g.add_node("source", "array_source", outputs="x", array=np.arange(5000.0), batch_size=500)
    g.add_node("sink", "array_sink", inputs="x",
               callback=lambda batch: threads.add(threading.current_thread()))
    g.run(out=tmp_path, quiet=True)
    assert threads == {threading.main_thread()}


def test_ctrl_c_during_an_array_run_returns_what_arrived_marked_partial(tmp_path):
    n = 50_000_000
    g = driftflow.Graph("array")
    g.add_node("source", "array_source", outputs="x", array=np.zeros(n), batch_size=1000)
    g.add_node("center", "centering", inputs="x", outputs="c")
    g.add_node("sink", "array_sink", inputs="c")
    results = run_interrupted(g, tmp_path, after_s=0.3)
    assert results.interrupted and results.status == "partial"
    got = results.streams["sink"].index
    assert 0 < len(got) < n
    assert np.array_equal(got, np.arange(len(got), dtype=np.uint64))
    assert f"array stopped after {len(got)} of {n} samples" in results.partial[0]


def test_a_graph_built_in_code_is_recorded_by_the_hash_of_its_text(tmp_path):
    g = driftflow.Graph("in_memory")
    g.add_node("source", "array_source", outputs="x", array=np.ones(10))
    g.add_node("center", "centering", inputs="x", outputs="c")
    g.add_node("sink", "csv_sink", inputs="c")
    results = g.run(out=tmp_path, quiet=True)
    graph = results.run["graph"]
    assert graph["kind"] == "graph given by the program, not a file"
    assert graph["resolved_text_sha256"] == hashlib.sha256(
        graph["resolved_text"].encode()).hexdigest()
    assert results.json["centering.json"]["run"]["graph_text_sha256"] == graph["resolved_text_sha256"]
    verify = subprocess.run([CLI, "verify", str(tmp_path)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr


def test_the_interpreter_exits_cleanly_after_a_run_that_failed_to_start(tmp_path):
    script = (
        "import numpy as np, driftflow\n"
        "g = driftflow.Graph('x')\n"
        "g.add_node('a', 'array_source', outputs='x', array=np.arange(10.0))\n"
        "g.add_node('b', 'array_sink', inputs='y', callback=print)\n"
        "try:\n"
        "    g.run(out=%r, quiet=True)\n"
        "except driftflow.GraphError as e:\n"
        "    print('refused')\n" % str(tmp_path))
    done = subprocess.run(["/usr/bin/python3", "-c", script], capture_output=True, text=True,
                          env=os.environ, timeout=60)
    assert done.returncode == 0 and "refused" in done.stdout, done.stderr
