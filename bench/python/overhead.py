"""The Python package's overhead on the standard chain (graphs/bench_chain.pbtxt:
file_source f32 -> centering -> ar_kalman -> null_sink): the same graph on the
same record run by `driftflow run` and by driftflow.Graph.run(), alternating,
both as whole processes (interpreter start and imports included) and, for
Python, the run() call alone.

    PYTHONPATH=build/python python3 bench/python/overhead.py [--samples N] [--rounds K]
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--samples", type=int, default=100_000_000)
parser.add_argument("--rounds", type=int, default=7)
parser.add_argument("--cli", default="build/bin/driftflow")
args = parser.parse_args()

work = tempfile.mkdtemp(prefix="driftflow_py_overhead_")
record = os.path.join(work, "bench_input.f32")
rng = np.random.default_rng(1)
(3.0 + rng.normal(0, 1, args.samples)).astype(np.float32).tofile(record)

cli = [args.cli, "run", "graphs/bench_chain.pbtxt", "--set", f"source.path={record}",
       "--out", os.path.join(work, "cli")]
python = [sys.executable, "-c",
          "import sys, time, driftflow\n"
          "g = driftflow.Graph.load('graphs/bench_chain.pbtxt', set={'source.path': sys.argv[1]})\n"
          "t = time.perf_counter(); g.run(out=sys.argv[2], quiet=True)\n"
          "print(time.perf_counter() - t)",
          record, os.path.join(work, "py")]

cli_s, py_s, py_run_s = [], [], []
try:
    for _ in range(args.rounds):
        for command, times in ((cli, cli_s), (python, py_s)):
            start = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True, check=True)
            times.append(time.perf_counter() - start)
            if command is python:
                py_run_s.append(float(done.stdout.strip().splitlines()[-1]))
finally:
    shutil.rmtree(work)

cli_median = statistics.median(cli_s)
print(f"samples {args.samples}, rounds {args.rounds} (alternating), medians:")
print(f"  driftflow run          {cli_median:.3f} s  ({cli_median / args.samples * 1e9:.1f} ns/sample)")
print(f"  python, whole process  {statistics.median(py_s):.3f} s  "
      f"({statistics.median(py_s) / cli_median:.3f}x the CLI)")
print(f"  python, run() alone    {statistics.median(py_run_s):.3f} s  "
      f"({statistics.median(py_run_s) / cli_median:.3f}x the CLI)")
ratios = [p / c for p, c in zip(py_s, cli_s)]
print(f"  per-round ratio, whole process: min {min(ratios):.3f}, max {max(ratios):.3f}")
