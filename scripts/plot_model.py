#!/usr/bin/env python3
"""Plots fga-model results: trajectory against ground truth and per-keyframe error.

Reads DIR/model_<dataset>_estimate.tum and DIR/model_<dataset>_truth.tum (written by
build/bin/fga-model) and writes DIR/model_<dataset>.png for every data set found
(or the ones named with --dataset).

    python3 scripts/plot_model.py [--results build/results] [--dataset walking ...]
"""

import argparse
import glob
import json
import os
import sys

import numpy as np

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_model: matplotlib not available ({e})")


def load_tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            rows.append([float(x) for x in line.split()])
    return np.array(rows)


def quat_to_rot(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rpe_translation(est, gt):
    """evo_rpe default: delta 1 frame, translation part of (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)."""
    out = []
    for i in range(len(est) - 1):
        Re, Rg = quat_to_rot(est[i, 4:]), quat_to_rot(gt[i, 4:])
        de = Re.T @ (est[i + 1, 1:4] - est[i, 1:4])
        dg = Rg.T @ (gt[i + 1, 1:4] - gt[i, 1:4])
        Rdg = Rg.T @ quat_to_rot(gt[i + 1, 4:])
        out.append(np.linalg.norm(Rdg.T @ (de - dg)))
    return np.array(out)


def plot(results, dataset):
    est = load_tum(os.path.join(results, f"model_{dataset}_estimate.tum"))
    gt = load_tum(os.path.join(results, f"model_{dataset}_truth.tum"))
    summary = {}
    js = os.path.join(results, f"model_{dataset}.json")
    if os.path.exists(js):
        with open(js) as f:
            summary = json.load(f)
    ate = np.linalg.norm(est[:, 1:4] - gt[:, 1:4], axis=1)
    rpe = rpe_translation(est, gt)

    fig, ax = plt.subplots(1, 2, figsize=(13, 5.5))
    ax[0].plot(gt[:, 1], gt[:, 2], "k-", lw=1.5, label="ground truth")
    ax[0].plot(est[:, 1], est[:, 2], "r--", lw=1.0, label="fga-model estimate")
    ax[0].set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    ax[0].axis("equal")
    ax[0].legend()
    title = f"{dataset}: {len(est)} keyframes"
    if summary:
        title += f", solver {summary.get('solver')}, {summary.get('precision')}"
    ax[0].set_title(title)

    k = np.arange(len(est))
    ax[1].plot(k, ate * 100, "b-", lw=1.0, label=f"position error (ATE RMSE {np.sqrt(np.mean(ate**2))*100:.1f} cm)")
    ax[1].plot(k[1:], rpe * 100, "g-", lw=1.0,
               label=f"RPE translation (RMSE {np.sqrt(np.mean(rpe**2))*100:.2f} cm, max {rpe.max()*100:.2f} cm)")
    ax[1].set_xlabel("keyframe")
    ax[1].set_ylabel("error [cm]")
    ax[1].legend()
    ax[1].grid(True, alpha=0.3)
    ax[1].set_title("per-keyframe error")
    fig.tight_layout()
    out = os.path.join(results, f"model_{dataset}.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    print(f"plot_model: wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default="build/results")
    ap.add_argument("--dataset", nargs="*")
    args = ap.parse_args()
    names = args.dataset
    if not names:
        names = sorted(os.path.basename(p)[len("model_"):-len("_estimate.tum")]
                       for p in glob.glob(os.path.join(args.results, "model_*_estimate.tum")))
    if not names:
        sys.exit(f"plot_model: no model_*_estimate.tum in {args.results} (run build/bin/fga-model first)")
    for n in names:
        plot(args.results, n)


if __name__ == "__main__":
    main()
