#!/usr/bin/env python3
"""Plots the QR engine sweep: cycles per block and utilization against NU.

Reads DIR/qr_engine.json (written by build/bin/bench_fga_qr_sweep) and writes
DIR/qr_engine.png: one column per block shape, top row cycles per block (with the
Update units' lower bound dashed), bottom row utilization = lower bound / cycles;
one line per (lanes, blocks in flight). The RTL's default configuration is circled.

    python3 scripts/plot_qr.py [--results build/results] [--out FILE]
"""

import argparse
import json
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_qr: matplotlib not available ({e})")


def shape_key(c):
    return (c["rows"], c["cols"], c["elim"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="build/results")
    ap.add_argument("--out", default=None, help="PNG (default RESULTS/qr_engine.png)")
    args = ap.parse_args()
    path = os.path.join(args.results, "qr_engine.json")
    try:
        with open(path) as f:
            configs = json.load(f)["configs"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"plot_qr: cannot read {path} ({e})")
    if not configs:
        sys.exit(f"plot_qr: no configurations in {path}")
    shapes = sorted({shape_key(c) for c in configs})
    fig, axes = plt.subplots(2, len(shapes), figsize=(6.5 * len(shapes), 8), squeeze=False)
    for col, shape in enumerate(shapes):
        rows = [c for c in configs if shape_key(c) == shape]
        series = sorted({(c["lanes"], c["blocks_in_flight"], c.get("groups", 1)) for c in rows})
        ax_c, ax_u = axes[0][col], axes[1][col]
        for lanes, bif, groups in series:
            # Configurations that did not finish (cycles 0, mismatches > 0) are left out.
            pts = sorted((c for c in rows if c["lanes"] == lanes and c["blocks_in_flight"] == bif
                          and c.get("groups", 1) == groups and c["cycles"] > 0),
                         key=lambda c: c["nu"])
            if not pts:
                continue
            nus = [c["nu"] for c in pts]
            label = f"lanes {lanes}, {bif} in flight" + (f", {groups} groups" if groups > 1 else "")
            marker = "s" if groups > 1 else "o"
            line, = ax_c.plot(nus, [c["cycles"] for c in pts], marker=marker, label=label,
                              linestyle="none" if len(pts) == 1 else "-")
            ax_u.plot(nus, [c["utilization"] for c in pts], marker="o", color=line.get_color(), label=label)
            for c in pts:
                if c.get("default"):
                    ax_c.plot([c["nu"]], [c["cycles"]], "o", ms=14, mfc="none", mec="k")
                    ax_u.plot([c["nu"]], [c["utilization"]], "o", ms=14, mfc="none", mec="k")
        for lanes in sorted({c["lanes"] for c in rows}):
            pts = sorted({(c["nu"], c["lower_bound_cycles"]) for c in rows if c["lanes"] == lanes})
            ax_c.plot([p[0] for p in pts], [p[1] for p in pts], "k--", lw=0.8, alpha=0.5)
        m, n, e = shape
        bad = sum(c["mismatches"] for c in rows)
        ax_c.set_title(f"{m}x{n}, {e} eliminated ({sum(c['vectors'] for c in rows)} blocks compared, "
                       f"{bad} mismatches)")
        ax_c.set_yscale("log")
        ax_c.set_ylabel("cycles per block (dashed: Update lower bound)")
        ax_u.set_ylabel("utilization = lower bound / cycles")
        ax_u.set_ylim(0, 1.05)
        for ax in (ax_c, ax_u):
            ax.set_xlabel("Update units (NU)")
            ax.grid(True, alpha=0.3)
        ax_u.legend(fontsize=7)
    fig.suptitle("fga_qr_engine: cycles per block and Update utilization (circle: RTL default)")
    fig.tight_layout()
    out = args.out or os.path.join(args.results, "qr_engine.png")
    fig.savefig(out, dpi=120)
    print(f"plot_qr: wrote {out}")


if __name__ == "__main__":
    main()
