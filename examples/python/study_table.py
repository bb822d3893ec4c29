"""The study's table from Python: graphs/static_drift.pbtxt on the bundled
record, twice (q and r estimated, then the values the study gives), the
table printed as the README shows it, and the Allan deviation drawn with
matplotlib.

    PYTHONPATH=build/python python3 examples/python/study_table.py [OUT_DIR]
"""

import os
import sys

import driftflow

out = sys.argv[1] if len(sys.argv) > 1 else "out/python_study"

# %% Run the graph as shipped, then with the study's q and r.
estimated = driftflow.Graph.load("graphs/static_drift.pbtxt").run(
    out=os.path.join(out, "estimated"), quiet=True)
given = driftflow.Graph.load("graphs/static_drift.pbtxt",
                             set={"kalman.q": 0.0005, "kalman.r": 0.006}).run(
    out=os.path.join(out, "given"), quiet=True)


# %% The table.
def column(results):
    identify = results.json["identify.json"]
    streams = {s["label"]: s for s in results.json["allan.json"]["streams"]}
    raw = streams["raw"]["bias_instability"]["mg"]
    filtered = streams["filtered"]["bias_instability"]["mg"]
    stationary = all(test["pvalue"] < 0.001 for test in identify["adf"])
    best = identify["best"]
    return {
        "stationarity (ADF)": "stationary in all three forms (p < 0.001)" if stationary
                              else "not stationary in every form",
        "model chosen": f"AR({best['p']})" if best["q"] == 0 else f"ARMA({best['p']},{best['q']})",
        "AR(1) coefficient": f"{best['ar'][0]:.4f}" if best["ar"] else "-",
        "zero-bias stability, raw": f"{raw:.3f} mg",
        "zero-bias stability, filtered": f"{filtered:.4f} mg",
        "ratio": f"{raw / filtered:.1f}",
    }


study = {"stationarity (ADF)": "stationary in all three forms", "model chosen": "AR(1)",
         "AR(1) coefficient": "0.0316", "zero-bias stability, raw": "0.3032 mg",
         "zero-bias stability, filtered": "0.0247 mg", "ratio": "12.3"}
ours, theirs = column(estimated), column(given)
print("| | the study | q and r estimated | q = 0.0005, r = 0.006 given |")
print("|---|---|---|---|")
for row in study:
    print(f"| {row} | {study[row]} | {ours[row]} | {theirs[row]} |")

# %% The Allan deviation of both runs.
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

figure, axes = plt.subplots(figsize=(7, 4.5))
for results, name in ((estimated, "q, r estimated"), (given, "q, r given")):
    for s in results.json["allan.json"]["streams"]:
        if s["label"] == "raw" and name != "q, r estimated":
            continue  # the same record both times
        mg_per_unit = s["bias_instability"]["mg"] / s["bias_instability"]["adev"]
        adev_mg = [a * mg_per_unit for a in s["adev"]]
        if s["label"] == "raw":
            # Drawn over the estimated filter's curve, which it nearly equals.
            axes.loglog(s["tau"], adev_mg, "k--", zorder=3, label="raw (centered)")
        else:
            axes.loglog(s["tau"], adev_mg, marker="o", markersize=3, label=f"filtered ({name})")
axes.set_xlabel("tau [s]")
axes.set_ylabel("Allan deviation [mg]")
axes.set_title("Bundled static record: centered vs Kalman-filtered")
axes.grid(True, which="both", alpha=0.3)
axes.legend()
figure.tight_layout()
figure.savefig(os.path.join(out, "allan.png"), dpi=120)
print("wrote", os.path.join(out, "allan.png"))
