#!/usr/bin/env python3
"""Per-column timeline of one QR engine block from a bench's phase log.

Run a QR engine bench with --phase-log (or FGA_PHASE_LOG=1) and give its output here:

  build/bin/tb_fga_qr_engine --gtest_filter='*SingleBlockLatency*' --phase-log > log.txt
  scripts/column_timeline.py log.txt [--context C] [--block B]

For each pivot k of the B-th block (0 = first) on context C it prints, relative to the
Evaluate unit's start on k: the Evaluate phases (dot product, tree, announcement, square
root, v_0, divide, publication) and the phases of the pivot job of reflection k (the job
holding column k + 1: D phase, tree, pivot-row term, scale, U phase, last write), when
column k + 1 was in (the engine's load, "-" if before the block's pivot 0) and when its
forwarded row k + 1 was copied (a chained block's, "-" if none), then the cycles between
consecutive pivots (the column's critical path) and their mean.
"""
import argparse
import sys
from collections import defaultdict

EVAL = ["EDot", "ETree", "ECheck", "EWaitG", "EAnn", "EQDot", "ESqrt", "EV0", "EDiv", "EPub"]
JOB = ["TDot", "TTree", "TRow", "TScale", "TUpd", "TDrain", "TIdle"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 2)[2])
    ap.add_argument("log", help="bench output with PH lines")
    ap.add_argument("--context", type=int, default=0, help="engine context (default 0)")
    ap.add_argument("--block", type=int, default=0,
                    help="which block on that context, 0 = first (default 0)")
    ap.add_argument("--time-per-cycle", type=int, default=2,
                    help="simulation time per clock cycle (the benches, tb/rtl_sim.hpp: 2)")
    a = ap.parse_args()
    try:
        lines = open(a.log).read().splitlines()
    except OSError as e:
        sys.exit(f"column_timeline.py: {a.log}: {e.strerror}")
    # Evaluate starts of pivot 0 on the context mark the blocks.
    block = -1
    hblock = -1           # the headers loaded on the context
    col_in = {}           # column -> cycle it was in (the next column's pattern came)
    row_in = {}           # forwarded row -> cycle it was copied
    ev = defaultdict(dict)
    job = defaultdict(dict)
    for n, line in enumerate(lines, 1):
        if not line.startswith("PH "):
            continue
        f = line.split()
        try:
            cyc = int(f[1]) // a.time_per_cycle
            if f[2] == "E":
                t, k, res, ph = int(f[3]), int(f[4]), int(f[5]), f[6]
                if t != a.context or res:
                    continue
                if k == 0 and ph == "EInit":
                    block += 1
                if block == a.block:
                    ev[k].setdefault(ph, cyc)
            elif f[2] == "U":
                ctx, k, piv, ph = int(f[5]), int(f[6]), int(f[7]), f[8]
                if ctx == a.context and piv and block == a.block:
                    job[k].setdefault(ph, cyc)
            elif f[2] == "H":
                hblock += int(f[3]) == a.context
            elif f[2] in ("L", "F"):
                ctx, i = int(f[3]), int(f[4])
                if ctx == a.context and hblock == a.block:
                    if f[2] == "F":
                        row_in.setdefault(i, cyc)
                    elif i > 0:
                        col_in.setdefault(i - 1, cyc)
            else:
                raise ValueError(f[2])
        except (IndexError, ValueError):
            sys.exit(f"column_timeline.py: {a.log}:{n}: not a phase-log line: {line!r}")
    if not ev:
        sys.exit(f"column_timeline.py: {a.log}: no block {a.block} on context {a.context} "
                 "(was the bench run with --phase-log?)")
    print("k    start  step | Evaluate: " + " ".join(p[1:] for p in EVAL) +
          " | pivot job: " + " ".join(p[1:] for p in JOB) + " | in: col row")
    steps = []
    prev = None
    for k in sorted(ev):
        s = ev[k].get("EInit")
        if s is None:
            continue
        step = s - prev if prev is not None else 0
        if prev is not None:
            steps.append(step)
        prev = s
        e = " ".join(str(ev[k][p] - s) if p in ev[k] else "-" for p in EVAL)
        j = " ".join(str(job[k][p] - s) if p in job[k] else "-" for p in JOB)
        c = str(col_in[k + 1] - s) if k + 1 in col_in and col_in[k + 1] > ev[0]["EInit"] else "-"
        r = str(row_in[k + 1] - s) if k + 1 in row_in else "-"
        print(f"{k:<4} {s:6d} {step:5d} | {e} | {j} | {c} {r}")
    if steps:
        print(f"mean cycles between pivots: {sum(steps) / len(steps):.1f} over {len(steps)} steps")


if __name__ == "__main__":
    main()
