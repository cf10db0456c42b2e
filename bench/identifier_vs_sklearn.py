#!/usr/bin/python3
# Identifier training, stabnet's Levenberg-Marquardt beside scikit-learn's
# MLPRegressor(solver="lbfgs"), on the same NARX record, split and error.
#
#   bench/identifier_vs_sklearn.py [--stabnet build/stabnet] [--work DIR] [--samples 20000] [--repeats 3]
#
# Debian's interpreter on purpose (/usr/bin/python3): python3-sklearn is a
# Debian package, installed by `make bench` (scripts/install-deps.sh --bench).
#
# The record: a known nonlinear NARX system driven by a multisine (40 lines
# in 0.01-0.5 cycles per sample, between -1.5 and 1.5), the same system as
# build/stabnet_ann_bench's BM_IdentifierLm20kKnownNarx:
#     w(k+1) = 0.6 w(k) - 0.2 w(k-1) + 0.5 tanh(u(k)) + 0.1 u(k-1) w(k)
# written as a stabnet identification CSV (time_s, upss_pu, omega_pu).
#
# Both tools learn the same thing from the same rows: the one-step map
# [w(k), w(k-1), w(k-2), u(k), u(k-1), u(k-2)] -> w(k+1) (n = 2 delays) with
# one hidden layer of 10 tanh neurons and a linear output, inputs and target
# scaled to [-1, 1] by the training block's range.
#   stabnet: `stabnet train-identifier` (LM, trainlm's defaults, early stop on
#            the validation block), which writes every sample's one-step
#            prediction and the block (train / validation / test) its target
#            belongs to (divideblock 70/15/15, in time order).
#   sklearn: fitted on the rows whose target is in the training block (it has
#            no use for a validation block: lbfgs does not stop early), and
#            again on training + validation, so that it is not short of data.
# The held-out error is computed here, by one function, for both: the NRMSE
# of the one-step prediction of w on the test block (rms error / standard
# deviation of w on that block), as `stabnet train-identifier` prints it.
# Wall time: stabnet's own training time (its model file's wall_s: division,
# normalisation, LM, the test block's errors) and sklearn's fit() call.
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor
import warnings

DELAYS = 2
HIDDEN = 10
SKLEARN_TOL = 1e-4  # MLPRegressor's default tol


def narx_record(samples, seed=1):
    rng = np.random.default_rng(seed)
    k = np.arange(samples, dtype=float)
    freqs = np.linspace(0.01, 0.5, 40, endpoint=False)
    phases = rng.uniform(0.0, 2.0 * math.pi, freqs.size)
    u = np.sin(2.0 * math.pi * np.outer(k, freqs) + phases).sum(axis=1)
    u = -1.5 + 3.0 * (u - u.min()) / (u.max() - u.min())
    w = np.zeros(samples)
    for i in range(1, samples - 1):
        w[i + 1] = 0.6 * w[i] - 0.2 * w[i - 1] + 0.5 * math.tanh(u[i]) + 0.1 * u[i - 1] * w[i]
    return k, u, w


def nrmse(measured, predicted):
    return float(np.sqrt(np.sum((measured - predicted) ** 2) / np.sum((measured - measured.mean()) ** 2)))


def read_predictions(path):
    t, u, w, p, block = [], [], [], [], []
    with open(path) as f:
        header = f.readline().strip().split(",")
        if header != ["time_s", "upss_pu", "omega_pu", "one_step_omega_pu", "block"]:
            sys.exit(f"{path}: unexpected header {header}")
        for line in f:
            a = line.strip().split(",")
            t.append(float(a[0]))
            u.append(float(a[1]))
            w.append(float(a[2]))
            p.append(float(a[3]) if a[3] else math.nan)
            block.append(a[4])
    return np.array(u), np.array(w), np.array(p), np.array(block)


def regressors(u, w):
    # Row j predicts target j + 1 from samples j, j-1, j-2.
    rows = np.arange(DELAYS, u.size - 1)
    x = np.column_stack([w[rows - i] for i in range(DELAYS + 1)] + [u[rows - i] for i in range(DELAYS + 1)])
    return rows + 1, x, w[rows + 1]


def scaler(values):
    lo, hi = values.min(axis=0), values.max(axis=0)
    return lambda v: 2.0 * (v - lo) / (hi - lo) - 1.0, lambda y: lo + (y + 1.0) * (hi - lo) / 2.0


def run_stabnet(stabnet, csv, work, seed, extra, tag):
    model = os.path.join(work, f"identifier_{tag}_{seed}.json")
    pred = os.path.join(work, f"predictions_{tag}_{seed}.csv")
    subprocess.run([stabnet, "train-identifier", "--data", csv, "--out", model, "--predictions", pred, "--quiet",
                    "--delays", str(DELAYS), "--hidden", str(HIDDEN), "--seed", str(seed)] + extra,
                   check=True, stdout=subprocess.DEVNULL)
    with open(model) as f:
        training = json.load(f)["training"]
    return pred, training


def run_sklearn(x, y, seed, tol, max_iter):
    model = MLPRegressor(hidden_layer_sizes=(HIDDEN,), activation="tanh", solver="lbfgs", tol=tol, max_iter=max_iter,
                         random_state=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        t0 = time.perf_counter()
        model.fit(x, y)
        wall = time.perf_counter() - t0
    return model, wall


def main():
    ap = argparse.ArgumentParser(description="Identifier training: stabnet LM beside scikit-learn lbfgs")
    ap.add_argument("--stabnet", default="build/stabnet")
    ap.add_argument("--work", default=None)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3, help="seeds 1..repeats for both tools")
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="stabnet_id_vs_sklearn_")
    os.makedirs(work, exist_ok=True)
    csv = os.path.join(work, "narx_record.csv")
    k, u, w = narx_record(a.samples)
    with open(csv, "w") as f:
        f.write("time_s,upss_pu,omega_pu\n")
        for i in range(a.samples):
            f.write(f"{k[i]:.1f},{u[i]!r},{w[i]!r}\n")

    # stabnet twice: with trainlm's stopping rules (its default: gradient of the
    # training MSE below 1e-7, 6 validation increases, 1000 epochs), and with
    # sklearn's tolerance. sklearn's lbfgs stops when the largest component of
    # the gradient of its loss, half the mean squared error, is <= tol = 1e-4;
    # stabnet's --min-gradient is on the 2-norm of the gradient of the mean
    # squared error, so 2e-4 there is the same tolerance, slightly stricter
    # (a 2-norm is never below the largest component).
    variants = (("stabnet LM, trainlm stop rules", [], "trainlm"),
                (f"stabnet LM, sklearn's tolerance (--min-gradient {2 * SKLEARN_TOL:g})",
                 ["--min-gradient", f"{2 * SKLEARN_TOL:g}"], "tol"))
    rows = []
    for seed in range(1, a.repeats + 1):
        for label, extra, tag in variants:
            pred, training = run_stabnet(a.stabnet, csv, work, seed, extra, tag)
            ru, rw, p, block = read_predictions(pred)
            target_idx, x, y = regressors(ru, rw)
            tb = block[target_idx]
            test = tb == "test"
            rows.append((label, seed, training["wall_s"], training["epochs"], nrmse(y[test], p[target_idx][test]),
                         training["stop_reason"]))

        for label, fit_rows in (("train", tb == "train"), ("train+validation", (tb == "train") | (tb == "validation"))):
            sx, _ = scaler(x[fit_rows])
            sy, uy = scaler(y[fit_rows].reshape(-1, 1))
            # Its defaults (tol 1e-4, max_iter 200), and for what it reaches when
            # given more time, a tolerance 1000x tighter (fit on train only).
            for tol, max_iter in ((SKLEARN_TOL, 200), (SKLEARN_TOL * 1e-3, 5000)):
                if tol != SKLEARN_TOL and label != "train":
                    continue
                model, wall = run_sklearn(sx(x[fit_rows]), sy(y[fit_rows].reshape(-1, 1)).ravel(), seed, tol, max_iter)
                yp = uy(model.predict(sx(x[test])).reshape(-1, 1)).ravel()
                rows.append((f"sklearn lbfgs tol={tol:g} max_iter={max_iter}, fit on {label}", seed, wall, model.n_iter_,
                             nrmse(y[test], yp), "max_iter reached" if model.n_iter_ >= max_iter else "tol"))

    print(f"record: {a.samples} samples of w(k+1) = 0.6 w(k) - 0.2 w(k-1) + 0.5 tanh(u(k)) + 0.1 u(k-1) w(k), "
          f"test block {int(test.sum())} one-step targets; {DELAYS} delays, {HIDDEN} tanh neurons")
    print(f"{'tool':60s} {'seed':>4s} {'wall s':>8s} {'iter':>6s} {'test NRMSE':>11s}  stop")
    for r in rows:
        print(f"{r[0]:60s} {r[1]:4d} {r[2]:8.3f} {r[3]:6d} {r[4]:11.3e}  {r[5]}")

    def median(tool, col):
        return float(np.median([r[col] for r in rows if r[0] == tool]))

    ref = f"sklearn lbfgs tol={SKLEARN_TOL:g} max_iter=200, fit on train"  # MLPRegressor's defaults but for the network's shape
    k_wall, k_err = median(ref, 2), median(ref, 4)
    print(f"medians over {a.repeats} seeds:")
    for label, _, _ in variants:
        print(f"  {label:60s} {median(label, 2):7.3f} s  NRMSE {median(label, 4):.3e}")
    print(f"  {ref:60s} {k_wall:7.3f} s  NRMSE {k_err:.3e}")
    judged = variants[1][0]
    s_wall, s_err = median(judged, 2), median(judged, 4)
    holds = s_err <= k_err and s_wall <= k_wall
    print(f"target (issue 17): stabnet reaches sklearn's held-out error in no more wall time; judged on '{judged}': "
          f"error {s_err / k_err:.3g}x sklearn's, time {s_wall / k_wall:.3g}x -> {'holds' if holds else 'does not hold'}")
    print(f"files: {work}")


if __name__ == "__main__":
    main()
