#!/usr/bin/python3
"""The standard chain across two processes, driftflow against gr-zeromq, in the same run.

    bench/network/compare_gr_zmq.py [--samples 2e7] [--runs 5] [--build build]
                                    [--curve] [--set NODE.PARAM=V ...]

Both read the same float32 file (3.0 + N(0,1), written once to /tmp by the
peer's common.py) and split the chain over TCP on 127.0.0.1:
  gr-zeromq: file_source -> add_const -> push_sink | pull_source -> iir_filter -> null_sink
             (../shared/peers/gr_zmq.py --variant chain)
  driftflow: bench/network/graphs/chain_capture.pbtxt (file_source f32 -> centering fixed ->
             network stream) | chain_process.pbtxt (network stream -> ar_kalman steady ->
             null_sink), each `driftflow run` in its own process.
Two rates per side:
  sink    samples / (last sample at the sink - first sample at the sink): the same
          definition on both sides (GNU Radio: the peer's t_first .. t_end; driftflow:
          null_sink's own "N samples in T s", first batch to end of stream).
  overall GNU Radio: from TX tb.run() to the RX sink having N (its start-up and the TCP
          connection excluded: the peer sleeps 2 s before 'go'); driftflow: from starting
          the capture process to the sink's end line, so our process start, plugin
          loading, connection and handshake are included.
Runs alternate (ours, theirs, ...) so both see the same machine load; prints each pair
and the median ratios, and one JSON line at the end. --curve runs ours with CURVE keys
(gr-zeromq has none; the ratio then says what encryption costs us).
Needs Debian's gnuradio (apt-get install -y --no-install-recommends gnuradio).
"""
import argparse
import json
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PEERS = os.path.normpath(os.path.join(ROOT, "..", "shared", "peers"))
SINK_LINE = re.compile(r"\[sink\] (\d+) samples in ([0-9.]+) s")


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def gnuradio_run(samples):
    out = subprocess.run(["/usr/bin/python3", os.path.join(PEERS, "gr_zmq.py"), str(samples),
                          "--variant", "chain"], check=True, capture_output=True, text=True)
    r = json.loads([l for l in out.stdout.splitlines() if l.startswith("{")][-1])
    if not r["ok"]:
        raise SystemExit("gr-zeromq lost samples: %s" % r)
    sink_s = r["wall_s"] - r["first_sample_s"]
    return {"sink": r["received"] / sink_s, "overall": r["samples_per_s"]}


def keys(cli, folder):
    for name in ("capture", "process"):
        subprocess.run([cli, "keygen", os.path.join(folder, name)], check=True,
                       capture_output=True)
    return [["--set", "network.centered.insecure=false",
             "--set", "network.centered.secret_key_file=" + os.path.join(folder, n + ".key"),
             "--set", "network.centered.trusted_key_file=" + os.path.join(folder, peer + ".pub")]
            for n, peer in (("capture", "process"), ("process", "capture"))]


def driftflow_run(cli, samples, path, sets, secure, out_dir):
    endpoint = "tcp://127.0.0.1:%d" % free_port()
    env = dict(os.environ, DRIFTFLOW_BIND=endpoint, DRIFTFLOW_CAPTURE=endpoint)
    capture_sets, process_sets = secure if secure else ([], [])
    process = subprocess.Popen(
        [cli, "run", os.path.join(HERE, "graphs", "chain_process.pbtxt"), "--out",
         os.path.join(out_dir, "process")] + process_sets,
        env=env, stderr=subprocess.PIPE, text=True)
    # The processing side connects first and waits, as gr_zmq.py's RX does.
    time.sleep(0.3)
    t_launch = time.monotonic()
    capture = subprocess.Popen(
        [cli, "run", os.path.join(HERE, "graphs", "chain_capture.pbtxt"), "--out",
         os.path.join(out_dir, "capture"), "--set", "source.path=" + path] +
        capture_sets + [a for s in sets for a in ("--set", s)],
        env=env, stderr=subprocess.PIPE, text=True)
    found, log = None, []
    for line in process.stderr:
        log.append(line)
        m = SINK_LINE.search(line)
        if m:
            found, t_end = m, time.monotonic()
    process.wait()
    capture_log = capture.communicate()[1]
    if process.returncode != 0 or capture.returncode != 0 or not found:
        raise SystemExit("driftflow run failed:\n" + "".join(log) + capture_log)
    n, seconds = int(found.group(1)), float(found.group(2))
    if n != samples:
        raise SystemExit("driftflow delivered %d of %d samples" % (n, samples))
    return {"sink": n / seconds, "overall": n / (t_end - t_launch)}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=float, default=2e7)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--curve", action="store_true", help="driftflow side with CURVE keys")
    parser.add_argument("--set", dest="sets", action="append", default=[],
                        help="extra --set for the capture graph (repeatable), e.g. "
                             "network.centered.sample_format=FLOAT32")
    args = parser.parse_args()
    n = int(args.samples)
    sys.path.insert(0, PEERS)
    import common  # noqa: E402  the peer's data helper: the same file for both
    path = common.ensure_data(n)
    common.warm_cache(path)
    cli = os.path.join(args.build, "bin", "driftflow")
    sink_ratios, overall_ratios = [], []
    with tempfile.TemporaryDirectory(prefix="driftflow_vs_grzmq_") as out_dir:
        secure = keys(cli, out_dir) if args.curve else None
        for run in range(args.runs):
            ours = driftflow_run(cli, n, path, args.sets, secure, out_dir)
            theirs = gnuradio_run(n)
            sink_ratios.append(ours["sink"] / theirs["sink"])
            overall_ratios.append(ours["overall"] / theirs["overall"])
            print("run %d: sink rate driftflow %.1f M/s, gr-zeromq %.1f M/s, ratio %.2f; "
                  "overall %.1f vs %.1f M/s, ratio %.2f"
                  % (run + 1, ours["sink"] / 1e6, theirs["sink"] / 1e6, sink_ratios[-1],
                     ours["overall"] / 1e6, theirs["overall"] / 1e6, overall_ratios[-1]),
                  flush=True)
    result = {"bench": "chain_vs_gr_zeromq", "samples": n, "runs": args.runs,
              "curve": args.curve, "sets": args.sets,
              "sink_ratio_median": statistics.median(sink_ratios),
              "sink_ratio_min": min(sink_ratios), "sink_ratio_max": max(sink_ratios),
              "overall_ratio_median": statistics.median(overall_ratios),
              "overall_ratio_min": min(overall_ratios), "overall_ratio_max": max(overall_ratios)}
    print("median ratio driftflow / gr-zeromq: sink %.2f (%.2f-%.2f), overall %.2f (%.2f-%.2f)"
          " over %d runs of %d samples%s"
          % (result["sink_ratio_median"], result["sink_ratio_min"], result["sink_ratio_max"],
             result["overall_ratio_median"], result["overall_ratio_min"],
             result["overall_ratio_max"], args.runs, n, ", driftflow with CURVE" if args.curve
             else ""))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
