#!/usr/bin/env python3
"""Compare slosh runs of the SPHERIC test-2 dam break with the experiment.

Usage: spheric_compare.py EXPERIMENT.dat RUN_DIR [RUN_DIR ...] [-o plot.png]

Each RUN_DIR holds the timeseries.csv of a run of assets/spheric-dambreak.toml
(its probes H2, H4, P1, P3). Prints, per run, over the time the run covers
(at most 0-6 s): the RMS error of the water heights H2 and H4 as a fraction
of the column height 0.55 m, and the P1 and P3 peaks (value, time) against
the measured ones; with -o, plots the four signals over the experiment's.
Needs numpy (and matplotlib for the plot).
"""
import argparse
import json
import os

import numpy as np

COLUMN = 0.55  # m, the water column's height
T_MAX = 6.0  # s, the window of the comparison


def load_experiment(path):
    # Whitespace-separated, one header line with names like "P1 (Pa)".
    with open(path) as f:
        header = f.readline()
    names = header.replace("Time (s)", "t").split()
    names = [n for n in names if not n.startswith("(")]
    data = np.loadtxt(path, skiprows=1)
    return {n: data[:, i] for i, n in enumerate(names)}


def load_run(run):
    ts = np.genfromtxt(os.path.join(run, "timeseries.csv"), delimiter=",", names=True)
    dr = None
    try:
        with open(os.path.join(run, "scene.toml")) as f:
            for line in f:
                if line.strip().startswith("dr ="):
                    dr = float(line.split("=")[1].split("#")[0])
    except OSError:
        pass
    status = None
    try:
        with open(os.path.join(run, "run.json")) as f:
            status = json.load(f).get("status")
    except OSError:
        pass
    return ts, dr, status


def figures(exp, ts):
    t = ts["t"]
    t_end = min(t[-1], T_MAX)
    out = {"t_end": float(t_end)}
    mask = (exp["t"] <= t_end)
    te = exp["t"][mask]
    for h in ("H2", "H4"):
        sim = np.interp(te, t, ts["probe_" + h])
        out[h + "_rms"] = float(np.sqrt(np.mean((sim - exp[h][mask]) ** 2)) / COLUMN)
    for p in ("P1", "P3"):
        # The run's peak against the measured peak, both in the first second
        # (the impact on the box).
        ms = t <= min(1.0, t_end)
        me = exp["t"] <= min(1.0, t_end)
        i = np.argmax(ts["probe_" + p][ms])
        j = np.argmax(exp[p][me])
        out[p + "_peak"] = (float(ts["probe_" + p][ms][i]), float(t[ms][i]))
        out[p + "_peak_exp"] = (float(exp[p][me][j]), float(exp["t"][me][j]))
        # The impact's mean over 0.40-0.50 s: a weakly compressible run's
        # pressure carries acoustic noise that a single peak samples.
        if t_end >= 0.5:
            ws = (t >= 0.4) & (t <= 0.5)
            we = (exp["t"] >= 0.4) & (exp["t"] <= 0.5)
            out[p + "_impact_mean"] = float(np.mean(ts["probe_" + p][ws]))
            out[p + "_impact_mean_exp"] = float(np.mean(exp[p][we]))
    at = lambda s, x: float(np.interp(x, t, s))
    if t_end >= 0.4:
        out["H4_at_0.4"] = at(ts["probe_H4"], 0.4)
        out["H4_at_0.4_exp"] = float(np.interp(0.4, exp["t"], exp["H4"]))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("experiment")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("-o", "--output")
    a = ap.parse_args()
    exp = load_experiment(a.experiment)
    runs = []
    for r in a.runs:
        ts, dr, status = load_run(r)
        f = figures(exp, ts)
        runs.append((r, ts, dr))
        print(f"{r}: dr = {dr} m, status {status}, 0 to {f['t_end']:.2f} s")
        print(f"  RMS height error / 0.55 m: H2 {f['H2_rms']:.4f}, H4 {f['H4_rms']:.4f}")
        for p in ("P1", "P3"):
            (v, tv), (ve, te) = f[p + "_peak"], f[p + "_peak_exp"]
            print(f"  {p} peak {v / 1e3:.2f} kPa at {tv:.3f} s (measured {ve / 1e3:.2f} kPa at {te:.3f} s)")
            if p + "_impact_mean" in f:
                print(f"  {p} mean over 0.40-0.50 s {f[p + '_impact_mean'] / 1e3:.2f} kPa (measured {f[p + '_impact_mean_exp'] / 1e3:.2f} kPa)")
        if "H4_at_0.4" in f:
            print(f"  H4 at 0.4 s: {f['H4_at_0.4']:.3f} m (measured {f['H4_at_0.4_exp']:.3f} m)")
    if a.output:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
        for k, name in enumerate(("H2", "H4", "P1", "P3")):
            axk = ax[k // 2][k % 2]
            m = exp["t"] <= T_MAX
            scale = 1.0 if name.startswith("H") else 1e-3
            axk.plot(exp["t"][m], exp[name][m] * scale, "k", lw=0.8, label="experiment")
            for r, ts, dr in runs:
                lab = f"{os.path.basename(os.path.normpath(r))} (dr = {dr} m)" if dr else r
                axk.plot(ts["t"], ts["probe_" + name] * scale, lw=0.8, label=lab)
            axk.set_ylabel(f"{name} ({'m' if name.startswith('H') else 'kPa'})")
            axk.grid(alpha=0.3)
        for axk in ax[1]:
            axk.set_xlabel("t (s)")
        ax[0][0].legend(fontsize=8)
        fig.suptitle("SPHERIC test 2: dam break over a box")
        fig.tight_layout()
        fig.savefig(a.output, dpi=120)
        print(f"plot: {a.output}")


if __name__ == "__main__":
    main()
