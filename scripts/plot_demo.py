#!/usr/bin/env python3
"""Plots the demo's trajectories: the RTL-in-the-loop estimate, the FP64 run and the truth.

Reads DIR/demo.json and DIR/demo_<dataset>_{rtl,fp64,truth}.tum (written by
build/bin/fga-demo) and writes DIR/demo_<dataset>.png: left the x-y track, right the
position error per keyframe of the RTL and the FP64 runs.

    python3 scripts/plot_demo.py [--results build/results]
"""

import argparse
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_demo: matplotlib not available ({e})")


def read_tum(path):
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            if len(v) != 8:
                sys.exit(f"plot_demo: {path}:{n}: expected 8 fields (t x y z qx qy qz qw), got {len(v)}")
            rows.append([float(x) for x in v])
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="build/results")
    a = ap.parse_args()
    path = os.path.join(a.results, "demo.json")
    if not os.path.exists(path):
        sys.exit(f"plot_demo: {path} not found (run make demo)")
    d = json.load(open(path))
    base = os.path.join(a.results, "demo_" + d["dataset"])
    rtl, fp64, truth = (read_tum(f"{base}_{k}.tum") for k in ("rtl", "fp64", "truth"))
    fig, (ax, ae) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax.plot([r[1] for r in truth], [r[2] for r in truth], "k-", lw=2, label="truth")
    ax.plot([r[1] for r in fp64], [r[2] for r in fp64], "b--", lw=1.5, label="FP64 model")
    ax.plot([r[1] for r in rtl], [r[2] for r in rtl], "r:", lw=1.5, label="RTL (fga_top) in the loop")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax.set_title(f"{d['dataset']}: {d['keyframes']} keyframes, window {d['window']}")
    err = lambda est: [math.dist(e[1:4], t[1:4]) * 100 for e, t in zip(est, truth)]
    ae.plot(err(fp64), "b-", label="FP64 model")
    ae.plot(err(rtl), "r:", label="RTL")
    ae.set_xlabel("keyframe")
    ae.set_ylabel("position error [cm]")
    ae.legend()
    ae.set_title(f"{d['solves']} RTL solves, {d['mismatches']} mismatching words")
    fig.tight_layout()
    out = base + ".png"
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
