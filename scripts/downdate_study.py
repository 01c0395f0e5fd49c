#!/usr/bin/env python3
"""How much cancellation norm down-dating would meet in a window's serial chain blocks.

Reads a linearized window written by the model (`fga-model --export-linear FILE
--export-only`), builds the serial tau-compressed elimination blocks in FP64 (numpy, the
order of docs/arithmetic-order.md does not matter here) and, at every pivot k, compares
the sum of squares of column k + 1 over rows >= k before reflection k (N) with the sum
over rows >= k + 1 after it (s = N - y'_k^2, what down-dating would compute). A small
s / N is cancellation: down-dating loses about log2(N / s) bits there.

  build/bin/fga-model --dataset walking --keyframes 30 --export-linear lin.json --export-only
  scripts/downdate_study.py lin.json [more.json ...]

Prints, per file, the pivots seen, the share with s / N below each threshold and the bits
lost (mean, max). docs/architecture.md ("What the target needs next") quotes it.
"""
import argparse
import json
import sys

import numpy as np

STATE = 15  # kStateDim: pose, velocity, bias


def load(path):
    try:
        with open(path) as f:
            d = json.load(f)
    except OSError as e:
        sys.exit(f"downdate_study.py: {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        sys.exit(f"downdate_study.py: {path}:{e.lineno}: not JSON: {e.msg}")
    for key in ("keyframes", "factors"):
        if key not in d:
            sys.exit(f"downdate_study.py: {path}: no field '{key}' (not an --export-linear file?)")
    buckets = [[] for _ in range(d["keyframes"])]
    for i, f in enumerate(d["factors"]):
        try:
            a = np.array(f["A"], dtype=float).reshape(f["rows"], f["cols"])
            b = np.array(f["b"], dtype=float).reshape(f["rows"])
            buckets[f["var"]].append((a, b))
        except (KeyError, ValueError, IndexError) as e:
            sys.exit(f"downdate_study.py: {path}: factors[{i}]: bad factor ({e})")
    return buckets


def ratios(buckets):
    """s / N at every pivot k with a column k + 1 to eliminate, over the whole chain."""
    out = []
    tau = []
    n = len(buckets)
    for j in range(n):
        cols = 2 * STATE + 1 if j + 1 < n else STATE + 1
        rows = [np.concatenate([r[:STATE], np.zeros(cols - STATE - 1), r[STATE:]]) for r in tau]
        for a, b in buckets[j]:
            for r in range(a.shape[0]):
                row = np.zeros(cols)
                row[:a.shape[1]] = a[r]
                row[-1] = b[r]
                rows.append(row)
        m = np.array(rows)
        n_elim = min(m.shape[0], cols - 1)
        for k in range(n_elim):
            x = m[k:, k].copy()
            s = x @ x
            if s == 0.0:
                continue
            before = m[k:, k + 1] @ m[k:, k + 1] if k + 1 < n_elim else None
            x0 = x[0]
            alpha = -np.copysign(np.sqrt(s), x0)
            v = x
            v[0] = x0 - alpha
            beta = 1.0 / (s - x0 * alpha)
            w = v @ m[k:, :]
            m[k:, :] -= beta * np.outer(v, w)
            if before:
                out.append((m[k + 1:, k + 1] @ m[k + 1:, k + 1]) / before)
        tau = [m[STATE + r, STATE:] for r in range(max(0, n_elim - STATE))] if j + 1 < n else []
    return np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 2)[2])
    ap.add_argument("files", nargs="+", help="--export-linear JSON files")
    a = ap.parse_args()
    for path in a.files:
        r = ratios(load(path))
        if r.size == 0:
            print(f"{path}: no pivot with a later column")
            continue
        bits = np.log2(1.0 / r)
        shares = ", ".join(f"< 2^-{t}: {100 * np.mean(r < 2.0 ** -t):.1f} %" for t in (1, 4, 8, 12))
        print(f"{path}: {r.size} pivots; s/N {shares}; bits lost mean {bits.mean():.2f}, "
              f"max {bits.max():.2f}")


if __name__ == "__main__":
    main()
