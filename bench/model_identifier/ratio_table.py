#!/usr/bin/python3
"""Per-series ratio of the whole identification, statsmodels vs ours, one run.

Run from the repository root with Debian's interpreter (python3-statsmodels),
after building bench_model_identifier:
    /usr/bin/python3 bench/model_identifier/ratio_table.py BUILD_DIR [DATA_DIR]
Prints a Markdown table (README.md beside this file).

Work on each series, as the C++ side's identify() with default options:
  adfuller(x, regression=r, autolag="AIC") for r in n, c, ct;
  acf(x, nlags=40, fft=True); pacf(x, nlags=40, method="ywadjusted");
  ARIMA(x, order=(p, 0, q), trend=t).fit() for p, q in 0..3, t in n, c;
  the best model's test_serial_correlation("ljungbox").
statsmodels runs first on every series, then bench_model_identifier times
ours (BM_Identify/<name>, DRIFTFLOW_IDENTIFY_SERIES) on the same samples, and
ours without the perturbed restarts (BM_IdentifyNoRestarts/<name>).
Both are wall-clock times (ours uses both cores; statsmodels one); the
statsmodels CPU time is printed too.

Series (12,000 samples where the record is that long):
  static_sim_uncentered  data/static_sim_100hz.csv (mean -9.8 m/s^2)
  tstick_z_centered      DATA_DIR/repoimu_tstick_static_100hz.csv col. 8, centered
  tstick_z_uncentered    the same, as is (mean +9.79 m/s^2)
  pendulum_static_x      DATA_DIR/repoimu_pendulum_static_segment1.csv col. 6
  pendulum_damped_x      DATA_DIR/repoimu_pendulum_damped_test03_trial1_segment1.csv col. 6
  random_walk            RandomState(1), cumsum of N(0,1)
  trend_ar1              0.01 t + AR(1) 0.9, RandomState(2)
  sunspots, nile         statsmodels.datasets (309 and 100 samples)
"""
import json, os, subprocess, sys, tempfile, time, warnings
import numpy as np
import statsmodels
import statsmodels.api as sm
from statsmodels.tsa.stattools import adfuller, acf, pacf
from statsmodels.tsa.arima.model import ARIMA

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
BUILD = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build")
DATA = sys.argv[2] if len(sys.argv) > 2 else os.path.abspath(os.path.join(REPO, "..", "shared", "data"))
N = 12000


def record(name, column):
    return np.loadtxt(os.path.join(DATA, name), delimiter=";", skiprows=2, usecols=column - 1)[:N]


def series():
    out = {"static_sim_uncentered": np.loadtxt(os.path.join(REPO, "data", "static_sim_100hz.csv"),
                                               skiprows=1)[:N]}
    if os.path.exists(os.path.join(DATA, "repoimu_tstick_static_100hz.csv")):
        z = record("repoimu_tstick_static_100hz.csv", 8)
        out["tstick_z_centered"] = z - z.mean()
        out["tstick_z_uncentered"] = z
        out["pendulum_static_x"] = record("repoimu_pendulum_static_segment1.csv", 6)
        out["pendulum_damped_x"] = record("repoimu_pendulum_damped_test03_trial1_segment1.csv", 6)
    out["random_walk"] = np.cumsum(np.random.RandomState(1).standard_normal(N))
    e = np.random.RandomState(2).standard_normal(N)
    ar = np.zeros(N)
    for t in range(1, N):
        ar[t] = 0.9 * ar[t - 1] + e[t]
    out["trend_ar1"] = 0.01 * np.arange(N) + ar
    out["sunspots"] = sm.datasets.sunspots.load_pandas().data["SUNACTIVITY"].to_numpy(dtype=float)
    out["nile"] = sm.datasets.nile.load_pandas().data["volume"].to_numpy(dtype=float)
    return out


def statsmodels_identify(x):
    warnings.simplefilter("ignore")
    for r in ("n", "c", "ct"):
        adfuller(x, regression=r, autolag="AIC")
    nlags = min(40, len(x) // 2 - 1)
    acf(x, nlags=nlags, fft=True)
    pacf(x, nlags=nlags, method="ywadjusted")
    best = None
    for t in ("n", "c"):
        for p in range(4):
            for q in range(4):
                res = ARIMA(x, order=(p, 0, q), trend=t).fit()
                if best is None or res.aic < best.aic:
                    best = res
    best.test_serial_correlation("ljungbox")


def main():
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for name, x in series().items():
            path = os.path.join(tmp, name + ".txt")
            np.savetxt(path, x, fmt="%.17g")
            files.append(f"{name}={path}")
            wall0, cpu0 = time.perf_counter(), time.process_time()
            statsmodels_identify(x)
            rows.append([name, len(x), time.perf_counter() - wall0, time.process_time() - cpu0])
            print(f"statsmodels {name}: {rows[-1][2]:.2f} s", file=sys.stderr, flush=True)
        env = dict(os.environ, DRIFTFLOW_IDENTIFY_SERIES=",".join(files))
        out = subprocess.run([os.path.join(BUILD, "bench", "model_identifier", "bench_model_identifier"),
                              "--benchmark_filter=BM_Identify(NoRestarts)?/", "--benchmark_format=json"],
                             env=env, check=True, capture_output=True, text=True).stdout
    ours, no_restarts = {}, {}
    for b in json.loads(out)["benchmarks"]:
        kind, name = b["name"].split("/")[:2]
        (ours if kind == "BM_Identify" else no_restarts)[name] = b["real_time"] / 1e3
    print(f"statsmodels {statsmodels.__version__}, numpy {np.__version__}; wall-clock seconds; "
          f"{os.cpu_count()} cores\n")
    print("| series | n | statsmodels | statsmodels CPU | ours | ratio | ours, no restarts | ratio |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, n, wall, cpu in rows:
        print(f"| {name} | {n} | {wall:.2f} s | {cpu:.2f} s | {ours[name]:.3f} s | {wall / ours[name]:.0f}x "
              f"| {no_restarts[name]:.3f} s | {wall / no_restarts[name]:.0f}x |")


if __name__ == "__main__":
    main()
