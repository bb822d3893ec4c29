#!/usr/bin/python3
"""The standard chain, driftflow against GNU Radio 3.10, in the same run.

    bench/compare_gnuradio.py [--samples 5e7] [--runs 5] [--build build] [--set NODE.PARAM=V ...]

Both read the same float32 file (3.0 + N(0,1), written once to /tmp by the
peer's common.py) and run file -> subtract 3.0 -> steady AR(1) Kalman
(phi 0.95, q 0.1, r 1.0) -> null sink:
  GNU Radio: ../shared/peers/gr_chain.py --variant chain_null (tb.run() timed)
  driftflow: driftflow run graphs/bench_chain.pbtxt (null_sink's rate: first
             batch to end of stream)
Runs alternate (ours, theirs, ours, ...) so both see the same machine load;
prints each pair and the median ratio, and one JSON line at the end.
Needs Debian's gnuradio (apt-get install -y --no-install-recommends gnuradio).
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEERS = os.path.normpath(os.path.join(ROOT, "..", "shared", "peers"))


def gnuradio_rate(samples):
    out = subprocess.run(["/usr/bin/python3", os.path.join(PEERS, "gr_chain.py"), str(samples),
                          "--variant", "chain_null"], check=True, capture_output=True, text=True)
    line = [l for l in out.stdout.splitlines() if l.startswith("{")][-1]
    return float(json.loads(line)["samples_per_s"])


def driftflow_rate(cli, graph, path, sets, out_dir):
    args = [cli, "run", graph, "--out", out_dir, "--set", "source.path=" + path]
    for s in sets:
        args += ["--set", s]
    out = subprocess.run(args, check=True, capture_output=True, text=True)
    found = re.findall(r"\[sink\] (\d+) samples in ([0-9.]+) s \(([0-9.e+]+) samples/s\)", out.stderr)
    if not found:
        raise SystemExit("no rate in driftflow's log:\n" + out.stderr)
    return float(found[-1][2])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=float, default=5e7)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--graph", default=os.path.join(ROOT, "graphs", "bench_chain.pbtxt"))
    parser.add_argument("--set", dest="sets", action="append", default=[],
                        help="extra --set for the driftflow graph (repeatable)")
    args = parser.parse_args()
    n = int(args.samples)
    sys.path.insert(0, PEERS)
    import common  # noqa: E402  the peer's data helper: the same file for both
    path = common.ensure_data(n)
    common.warm_cache(path)
    cli = os.path.join(args.build, "bin", "driftflow")
    ratios = []
    with tempfile.TemporaryDirectory(prefix="driftflow_vs_gr_") as out_dir:
        for run in range(args.runs):
            ours = driftflow_rate(cli, args.graph, path, args.sets, out_dir)
            theirs = gnuradio_rate(n)
            ratios.append(ours / theirs)
            print("run %d: driftflow %.1f M/s, GNU Radio %.1f M/s, ratio %.2f"
                  % (run + 1, ours / 1e6, theirs / 1e6, ours / theirs), flush=True)
    median = statistics.median(ratios)
    print("median ratio driftflow / GNU Radio: %.2f (min %.2f, max %.2f) over %d runs of %d samples"
          % (median, min(ratios), max(ratios), len(ratios), n))
    print(json.dumps({"bench": "chain_vs_gnuradio", "samples": n, "runs": len(ratios),
                      "ratio_median": median, "ratio_min": min(ratios), "ratio_max": max(ratios)}))


if __name__ == "__main__":
    main()
