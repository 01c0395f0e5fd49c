#!/usr/bin/env python3
"""GTSAM peer check of the golden model (issue 3).

Reads a problem exported by `fga-model --export` (raw IMU samples between keyframes,
LiDAR relative poses, GPS fixes, noise models, priors, initial values) and the
model's linearization `fga-model --export-linear` (each factor's A and b at the
initial values, plus the model's batch optimum), builds the same graph with GTSAM's
ImuFactor (tangent preintegration), bias BetweenFactor, GPSFactor, BetweenFactorPose3
and priors, and

  * compares the linearization factor by factor: A^T A and A^T b of GTSAM and of the
    model, relative Frobenius difference per factor (the prior's three GTSAM factors
    stacked against the model's 15-row prior);
  * optimizes with tight tolerances and compares the solutions (position);
  * (unless --check) times GTSAM's linearization, linear solve (Cholesky and QR), full
    Levenberg-Marquardt and an iSAM2 update per keyframe.

Writes build/results/gtsam_<dataset>.json. With --check it is a test: exit 1 when
the agreement is worse than --tol-lin / --tol-pos (defaults 1e-6 and 1e-6 m).

    python3 bench/gtsam_baseline.py --model build/bin/fga-model --dataset walking --keyframes 30
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import gtsam
except ImportError as e:  # pragma: no cover
    print(f"gtsam_baseline: gtsam not importable ({e}); skipped")
    sys.exit(77)

try:
    from importlib.metadata import version as _pkg_version
    GTSAM_VERSION = _pkg_version("gtsam")
except Exception:  # pragma: no cover
    GTSAM_VERSION = getattr(gtsam, "__version__", "unknown")

X = gtsam.symbol_shorthand.X
V = gtsam.symbol_shorthand.V
B = gtsam.symbol_shorthand.B


def check_chart():
    """The model uses Pose3's Expmap/Logmap chart; GTSAM must too."""
    T = gtsam.Pose3(gtsam.Rot3.RzRyRx(0.5, -0.2, 0.7), np.array([4.0, -1.0, 2.0]))
    a = gtsam.Pose3.Logmap(T)
    b = gtsam.Pose3().localCoordinates(T)
    if np.abs(a - b).max() > 1e-12:
        sys.exit("gtsam_baseline: this GTSAM's Pose3 chart is not the Logmap one "
                 "(built without GTSAM_POSE3_EXPMAP); the comparison would be meaningless")


def state_pose(s):
    return gtsam.Pose3(gtsam.Rot3(np.array(s["R"]).reshape(3, 3)), np.array(s["p"]))


def state_bias(s):
    return gtsam.imuBias.ConstantBias(np.array(s["bias_acc"]), np.array(s["bias_gyro"]))


def imu_params(pb):
    g = -pb["gravity"][2]
    p = gtsam.PreintegrationParams.MakeSharedU(g)
    imu = pb["imu"]
    p.setAccelerometerCovariance(np.eye(3) * imu["acc_sigma"] ** 2)
    p.setGyroscopeCovariance(np.eye(3) * imu["gyro_sigma"] ** 2)
    p.setIntegrationCovariance(np.eye(3) * imu["integration_sigma2"])
    return p


def build(pb):
    """The graph in the model's chain order; returns graph, values, factor map."""
    n = pb["keyframes"]
    params = imu_params(pb)
    sig = np.array(pb["prior_sigmas"])
    graph = gtsam.NonlinearFactorGraph()
    # model factor index -> list of gtsam factor indices
    groups = []
    prior = pb["prior"]
    graph.add(gtsam.PriorFactorPose3(X(0), state_pose(prior), gtsam.noiseModel.Diagonal.Sigmas(sig[0:6])))
    graph.add(gtsam.PriorFactorVector(V(0), np.array(prior["v"]), gtsam.noiseModel.Diagonal.Sigmas(sig[6:9])))
    graph.add(gtsam.PriorFactorConstantBias(B(0), state_bias(prior), gtsam.noiseModel.Diagonal.Sigmas(sig[9:15])))
    per_kf = {}
    kinds = [("prior", 0, [0, 1, 2])]
    lidar_noise = gtsam.noiseModel.Diagonal.Sigmas(np.array(pb["lidar_sigmas"]))
    gps_noise = gtsam.noiseModel.Isotropic.Sigma(3, pb["gps_sigma"])
    imu_cfg = pb["imu"]
    for j in range(n):
        if pb["gps"][j] is not None:
            kinds.append(("gps", j, [graph.size()]))
            graph.add(gtsam.GPSFactor(X(j), np.array(pb["gps"][j]), gps_noise))
        if j + 1 < n:
            iv = pb["intervals"][j]
            Z = gtsam.Pose3(gtsam.Rot3(np.array(iv["lidar"]["R"]).reshape(3, 3)), np.array(iv["lidar"]["p"]))
            kinds.append(("lidar", j, [graph.size()]))
            graph.add(gtsam.BetweenFactorPose3(X(j), X(j + 1), Z, lidar_noise))
            bh = np.array(iv["bias_hat"])
            pim = gtsam.PreintegratedImuMeasurements(params, gtsam.imuBias.ConstantBias(bh[:3], bh[3:]))
            dt_sum = 0.0
            for s in iv["imu"]:
                pim.integrateMeasurement(np.array(s[1:4]), np.array(s[4:7]), s[0])
                dt_sum += s[0]
            kinds.append(("imu", j, [graph.size()]))
            graph.add(gtsam.ImuFactor(X(j), V(j), X(j + 1), V(j + 1), B(j), pim))
            sq = np.sqrt(dt_sum)
            bsig = np.r_[np.full(3, imu_cfg["acc_bias_sigma"] * sq), np.full(3, imu_cfg["gyro_bias_sigma"] * sq)]
            kinds.append(("bias", j, [graph.size()]))
            graph.add(gtsam.BetweenFactorConstantBias(B(j), B(j + 1), gtsam.imuBias.ConstantBias(),
                                                      gtsam.noiseModel.Diagonal.Sigmas(bsig)))
    return graph, kinds


def values_from(states):
    v = gtsam.Values()
    for i, s in enumerate(states):
        v.insert(X(i), state_pose(s))
        v.insert(V(i), np.array(s["v"]))
        v.insert(B(i), state_bias(s))
    return v


# Column offsets of each GTSAM key inside a model block [x_var (15) | x_var+1 (15)].
def key_columns(key, var):
    sym = gtsam.Symbol(key)
    ch, idx = chr(sym.chr()), sym.index()
    base = 15 * (idx - var)
    if ch == "x":
        return base, 6
    if ch == "v":
        return base + 6, 3
    if ch == "b":
        return base + 9, 6
    raise ValueError(ch)


def gtsam_block(lin_graph, indices, var, cols):
    rows = []
    rhs = []
    for gi in indices:
        jf = lin_graph.at(gi)
        A, b = jf.jacobian()
        full = np.zeros((A.shape[0], cols))
        c = 0
        for key in jf.keys():
            off, width = key_columns(key, var)
            full[:, off:off + width] = A[:, c:c + width]
            c += width
        rows.append(full)
        rhs.append(b)
    return np.vstack(rows), np.concatenate(rhs)


def compare_linearization(pb, lin, graph, kinds, values):
    lg = graph.linearize(values)
    model = lin["factors"]
    if len(model) != len(kinds):
        sys.exit(f"gtsam_baseline: {len(model)} model factors vs {len(kinds)} GTSAM groups")
    worst = {}
    worst_all = 0.0
    for mf, (kind, var, idx) in zip(model, kinds):
        if mf["type"] != kind or mf["var"] != var:
            sys.exit(f"gtsam_baseline: factor order differs: model {mf['type']}@{mf['var']} vs {kind}@{var}")
        Am = np.array(mf["A"]).reshape(mf["rows"], mf["cols"])
        bm = np.array(mf["b"])
        Ag, bg = gtsam_block(lg, idx, var, mf["cols"])
        H_m, H_g = Am.T @ Am, Ag.T @ Ag
        g_m, g_g = Am.T @ bm, Ag.T @ bg
        rel_h = np.linalg.norm(H_m - H_g) / max(np.linalg.norm(H_g), 1e-300)
        rel_g = np.linalg.norm(g_m - g_g) / max(np.linalg.norm(g_g), 1e-300)
        rel = max(rel_h, rel_g)
        worst_all = max(worst_all, rel)
        if rel > worst.get(kind, (-1.0,))[0]:
            worst[kind] = (rel, var, rel_h, rel_g)
    return worst_all, worst


def max_pos_diff(values, states):
    return max(np.linalg.norm(values.atPose3(X(i)).translation() - np.array(s["p"])) for i, s in enumerate(states))


def timeit(fn, reps):
    fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default="build/bin/fga-model", help="fga-model binary (to export the problem)")
    ap.add_argument("--dataset", default="walking")
    ap.add_argument("--keyframes", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--problem", help="use this exported problem instead of running fga-model")
    ap.add_argument("--linear", help="use this exported linearization")
    ap.add_argument("--out", default="build/results")
    ap.add_argument("--check", action="store_true", help="agreement only; exit 1 when out of tolerance")
    ap.add_argument("--tol-lin", type=float, default=1e-6)
    ap.add_argument("--tol-pos", type=float, default=1e-6)
    args = ap.parse_args()

    check_chart()
    tmp = None
    if not args.problem or not args.linear:
        tmp = tempfile.mkdtemp(prefix="gtsam_baseline_")
        args.problem = os.path.join(tmp, "problem.json")
        args.linear = os.path.join(tmp, "linear.json")
        subprocess.run([args.model, "--dataset", args.dataset, "--keyframes", str(args.keyframes),
                        "--seed", str(args.seed), "--export", args.problem, "--export-linear", args.linear,
                        "--export-only", "--quiet"], check=True)
    with open(args.problem) as f:
        pb = json.load(f)
    with open(args.linear) as f:
        lin = json.load(f)
    n = pb["keyframes"]

    graph, kinds = build(pb)
    init = values_from(pb["initial"])
    lin_point = values_from(lin["linearization_point"])
    lin_max, per_kind = compare_linearization(pb, lin, graph, kinds, lin_point)

    lmp = gtsam.LevenbergMarquardtParams()
    lmp.setRelativeErrorTol(1e-12)
    lmp.setAbsoluteErrorTol(1e-12)
    lmp.setMaxIterations(100)
    opt = gtsam.LevenbergMarquardtOptimizer(graph, init, lmp)
    result = opt.optimize()
    sol_diff = max_pos_diff(result, lin["optimized"])
    gtsam_cost = graph.error(result)
    gtsam_cost_at_model = graph.error(values_from(lin["optimized"]))
    print(f"  GTSAM LM: {opt.iterations()} iterations; GTSAM's cost at the model's optimum {gtsam_cost_at_model:.9g}")

    print(f"gtsam_baseline: {pb['dataset']}, {n} keyframes, gtsam {GTSAM_VERSION}")
    for kind, (rel, var, rh, rg) in sorted(per_kind.items()):
        print(f"  {kind:6s} worst rel. diff {rel:.3e} (A^T A {rh:.3e}, A^T b {rg:.3e}) at x{var}")
    print(f"  linearization agreement (max over factors): {lin_max:.3e}")
    print(f"  solution max |p_gtsam - p_model|: {sol_diff:.3e} m "
          f"(cost gtsam {gtsam_cost:.9g}, model {lin['optimized_cost']:.9g})")

    out = {
        "dataset": pb["dataset"],
        "keyframes": n,
        "gtsam_version": GTSAM_VERSION,
        "lin_agreement_max_rel": lin_max,
        "lin_agreement_per_type": {k: v[0] for k, v in per_kind.items()},
        "solution_max_pos_diff_m": sol_diff,
        "gtsam_final_cost": gtsam_cost,
        "model_final_cost": lin["optimized_cost"],
    }
    if args.check:
        ok = lin_max <= args.tol_lin and sol_diff <= args.tol_pos
        print("gtsam_baseline: " + ("PASS" if ok else "FAIL") +
              f" (tolerances {args.tol_lin:g} relative, {args.tol_pos:g} m)")
        sys.exit(0 if ok else 1)

    # ------------------------------------------------------------------ timing
    reps = 20
    linearize_s = timeit(lambda: graph.linearize(init), reps)
    lg = graph.linearize(init)
    ordering = gtsam.Ordering()
    for i in range(n):
        for k in (X(i), V(i), B(i)):
            ordering.push_back(k)
    chol_s = timeit(lambda: lg.optimize(ordering), reps)
    try:
        qr_s = timeit(lambda: lg.eliminateSequential(ordering, gtsam.EliminateQR).optimize(), reps)
    except Exception:  # pragma: no cover - older wrappers
        qr_s = float("nan")
    lm_runs = []
    iters = 0
    for _ in range(5):
        o = gtsam.LevenbergMarquardtOptimizer(graph, init, gtsam.LevenbergMarquardtParams())
        t0 = time.perf_counter()
        o.optimize()
        lm_runs.append(time.perf_counter() - t0)
        iters = o.iterations()
    # iSAM2: one update per keyframe with that keyframe's factors and initial value.
    isam = gtsam.ISAM2()
    upd = []
    gi = 0
    factors_of = {}
    for kind, var, idx in kinds:
        last = var if kind in ("prior", "gps") else var + 1
        factors_of.setdefault(last, []).extend(idx)
    for j in range(n):
        g = gtsam.NonlinearFactorGraph()
        for i in factors_of.get(j, []):
            g.add(graph.at(i))
        v = gtsam.Values()
        s = pb["initial"][j]
        v.insert(X(j), state_pose(s))
        v.insert(V(j), np.array(s["v"]))
        v.insert(B(j), state_bias(s))
        t0 = time.perf_counter()
        isam.update(g, v)
        upd.append(time.perf_counter() - t0)
    out.update({
        "linearize_us": linearize_s * 1e6,
        "chol_solve_us": chol_s * 1e6,
        "qr_solve_us": qr_s * 1e6,
        "lm_ms": float(np.median(lm_runs)) * 1e3,
        "lm_iterations": iters,
        "isam2_update_us": float(np.mean(upd[1:])) * 1e6,
        "timing_note": "one process, python wrapper overhead included; linear solve = "
                       "GaussianFactorGraph.optimize (multifrontal Cholesky) and sequential QR",
        "model_linearize_us": lin.get("model_linearize_us"),
        "model_serial_solve_us": lin.get("model_serial_solve_us"),
        "model_lm_ms": lin.get("model_lm_ms"),
        "model_lm_iterations": lin.get("model_lm_iterations"),
    })
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"gtsam_{pb['dataset']}.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=2)
    print(f"  linearize {out['linearize_us']:.0f} us, Cholesky {out['chol_solve_us']:.0f} us, "
          f"QR {out['qr_solve_us']:.0f} us, LM {out['lm_ms']:.2f} ms ({iters} it), "
          f"iSAM2 update {out['isam2_update_us']:.0f} us")
    if lin.get("model_lm_ms") is not None:
        print(f"  model (same graph): linearize {lin['model_linearize_us']:.0f} us, serial chain solve "
              f"{lin['model_serial_solve_us']:.0f} us, LM {lin['model_lm_ms']:.2f} ms ({lin['model_lm_iterations']} it)")
    print(f"  wrote {path}")


if __name__ == "__main__":
    main()
