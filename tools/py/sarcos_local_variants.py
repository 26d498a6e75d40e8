#!/usr/bin/env python3
"""Local-model variants on a SARCOS tuning fold (issue 19's candidates, measured on fold 0 only).

ILO-GMR's tuned SARCOS setting is N = 200, M = 1: one Gaussian on the N nearest training rows
(standardized), i.e. a local linear regression with a ridge on the covariance's diagonal. This
script measures, in NumPy on the same fold and standardization as tools/py/sarcos_peers.py, what
each candidate local model would change against that reference:

  uniform      the reference (ridge 1e-4 on every diagonal, as ilogmr-sarcos)
  tricube      each local row weighted by (1 - (d / d_max)^3)^3 (LOESS)
  gcv-shared   the ridge per query by generalized cross-validation on the local set (one for the
               7 joints: the sum of their GCV scores relative to their variances), from 1e-6..1
  gcv-joint    the same, one ridge per joint
  linear-metric  the search's inputs scaled by a relevance per input: the norm over the 7 joints of
               the global least-squares coefficients (incremental from X'X, X'Y)
  gpr-metric   an upper bound for any learned metric: the search's inputs scaled by 1 / length scale
               of the GPR peer's ARD kernel (--gpr-peers peers.json), one search per joint
  local-gp-N   a local GP: per joint, the N nearest rows in the GPR peer's ARD metric and the exact
               GP posterior mean on them with its kernel (N = 200, 400; the prior mean the local
               rows' mean)

  input-groups the input groups' framings (ilogmr-sarcos): one local model per union of the
               positions, velocities and accelerations (seven), each searching in its union and
               regressing on all 21 inputs, averaged with equal weights
  input-groups-own  the same, each regressing on its own union's inputs only
  input-groups-loo  the same as input-groups, weighed by 1 / (leave-one-out MSE on its local set)
  input-groups-stack  the seven framings combined per joint with weights >= 0 summing to 1, learned on
               the training rows' leave-one-out predictions (each row's N nearest other rows)
  input-groups-ls  the same with unconstrained least-squares weights

Prints joint-1 and 7-joint mean nMSE per variant.
"""
import argparse
import os
import re
import sys

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import json  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import nnls  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from local_gmr import N_INPUTS, N_OUTPUTS, load_sarcos, nmse  # noqa: E402
from sarcos_peers import Fold  # noqa: E402

REG = 1e-4
GRID = np.logspace(-6, 0, 13)


def local_fit(X, Y, idx, w):
    """Weighted mean and covariance of the joint [x, y] rows idx, ridge REG on the diagonal."""
    Z = np.hstack([X[idx], Y[idx]])
    w = w / w.sum()
    mu = w @ Z
    C = (Z - mu).T @ ((Z - mu) * w[:, None])
    C[np.diag_indices(len(C))] += REG
    return mu, C


def predict_gmr1(f, scale=None, weights="uniform", N=200):
    """Local one-Gaussian GMR at every test row of fold f (standardized outputs)."""
    scale = np.ones(N_INPUTS) if scale is None else scale
    tree = cKDTree(f.Xtr * scale)
    P = np.empty((len(f.Xte), N_OUTPUTS))
    for i, q in enumerate(f.Xte):
        d, idx = tree.query(q * scale, N)
        w = (1 - (d / (d[-1] * 1.0001)) ** 3) ** 3 if weights == "tricube" else np.ones(N)
        mu, C = local_fit(f.Xtr, f.Ytr, idx, w)
        P[i] = mu[N_INPUTS:] + C[N_INPUTS:, :N_INPUTS] @ np.linalg.solve(C[:N_INPUTS, :N_INPUTS], q - mu[:N_INPUTS])
    return P


GROUPS = [list(range(7 * g, 7 * g + 7)) for g in range(3)]
INPUT_GROUPS = [sum((GROUPS[g] for g in range(3) if mask >> g & 1), []) for mask in (1, 2, 4, 3, 5, 6, 7)]


def predict_framing(f, dims, own, N=200):
    """One framing's local linear model (ridge REG): its predictions and leave-one-out MSE per query."""
    tree = cKDTree(f.Xtr[:, dims])
    _, I = tree.query(f.Xte[:, dims], N)
    cols = dims if own else list(range(N_INPUTS))
    P, loo = np.empty((len(f.Xte), N_OUTPUTS)), np.empty(len(f.Xte))
    for i, q in enumerate(f.Xte):
        X, Y = f.Xtr[I[i]][:, cols], f.Ytr[I[i]]
        mx, my = X.mean(0), Y.mean(0)
        Xc = X - mx
        A = Xc.T @ Xc / N + REG * np.eye(len(cols))
        B = np.linalg.solve(A, Xc.T @ (Y - my) / N)
        P[i] = my + (q[cols] - mx) @ B
        h = np.einsum("ij,ji->i", Xc, np.linalg.solve(A, Xc.T)) / N + 1.0 / N
        loo[i] = (((Y - my - Xc @ B) / (1 - h)[:, None]) ** 2).mean()
    return P, loo


def predict_input_groups(f, own=False, loo_weights=False):
    runs = [predict_framing(f, dims, own) for dims in INPUT_GROUPS]
    P = np.stack([p for p, _ in runs])
    w = np.stack([1.0 / e for _, e in runs]) if loo_weights else np.ones(P.shape[:2])
    return (w[:, :, None] * P).sum(0) / w.sum(0)[:, None]


def loo_framing(f, dims, N=200, chunk=256):
    """One framing's leave-one-out predictions of the training rows: each row from the same local
    linear model on its N nearest other training rows (in the framing's dims)."""
    _, I = cKDTree(f.Xtr[:, dims]).query(f.Xtr[:, dims], N + 1)
    own = I == np.arange(len(I))[:, None]
    own[~own.any(1), -1] = True  # a tie at distance 0 hid the row: drop the farthest instead
    I = I[~own].reshape(len(I), N)
    P = np.empty(f.Ytr.shape)
    for s in range(0, len(I), chunk):
        X, Y = f.Xtr[I[s:s + chunk]], f.Ytr[I[s:s + chunk]]
        mx, my = X.mean(1), Y.mean(1)
        Xc = X - mx[:, None]
        A = np.einsum("mni,mnj->mij", Xc, Xc) / N + REG * np.eye(N_INPUTS)
        B = np.linalg.solve(A, np.einsum("mni,mnk->mik", Xc, Y - my[:, None]) / N)
        P[s:s + chunk] = my + np.einsum("mi,mik->mk", f.Xtr[s:s + chunk] - mx, B)
    return P


def predict_input_groups_stacked(f, simplex):
    """The seven framings weighed per joint by least squares on their leave-one-out predictions."""
    T = np.stack([predict_framing(f, dims, False)[0] for dims in INPUT_GROUPS])
    L = np.stack([loo_framing(f, dims) for dims in INPUT_GROUPS])
    P = np.empty(T.shape[1:])
    for j in range(N_OUTPUTS):
        F, y = L[:, :, j].T, f.Ytr[:, j]
        if simplex:  # the sum-to-one row weighed heavily
            lam = 1e4 * np.sqrt(len(y))
            w, _ = nnls(np.vstack([F, lam * np.ones(len(T))]), np.r_[y, lam])
        else:
            w = np.linalg.lstsq(F, y, rcond=None)[0]
        P[:, j] = T[:, :, j].T @ w
    return P


def predict_gcv(f, per_joint, N=200):
    """Local ridge regression, the ridge per query (and per joint) by GCV on the local set."""
    tree = cKDTree(f.Xtr)
    P = np.empty((len(f.Xte), N_OUTPUTS))
    for i, q in enumerate(f.Xte):
        _, idx = tree.query(q, N)
        Xl, Yl = f.Xtr[idx], f.Ytr[idx]
        mx, my = Xl.mean(0), Yl.mean(0)
        U, s, Vt = np.linalg.svd(Xl - mx, full_matrices=False)
        UtY = U.T @ (Yl - my)
        best_score, best_lam = np.full(N_OUTPUTS, np.inf), np.zeros(N_OUTPUTS)
        for lam in GRID:
            g = s ** 2 / (s ** 2 + N * lam)
            rss = ((Yl - my - U @ (g[:, None] * UtY)) ** 2).sum(0)
            gcv = N * rss / (N - 1 - g.sum()) ** 2
            score = gcv if per_joint else np.full(N_OUTPUTS, (gcv / Yl.var(0)).sum())
            better = score < best_score
            best_score[better], best_lam[better] = score[better], lam
        qc = Vt @ (q - mx)
        for j in range(N_OUTPUTS):
            P[i, j] = my[j] + qc @ (s / (s ** 2 + N * best_lam[j]) * UtY[:, j])
    return P


def gpr_scales(path):
    """1 / length scale per joint from the GPR peer's kernels in peers.json."""
    doc = json.load(open(path))
    gpr = next(r for r in doc["results"] if r["method"] == "gpr")
    out = []
    for k in gpr["kernels"]:
        ls = np.array([float(v) for v in re.search(r"length_scale=\[([^\]]*)\]", k).group(1).split(",")])
        out.append(1.0 / ls)
    return out


def gpr_kernels(path):
    """(signal variance, length scales, noise variance) per joint from the GPR peer's kernels."""
    doc = json.load(open(path))
    gpr = next(r for r in doc["results"] if r["method"] == "gpr")
    out = []
    for k in gpr["kernels"]:
        s2 = float(re.match(r"([\d.e+-]+)\*\*2", k).group(1)) ** 2
        ls = np.array([float(v) for v in re.search(r"length_scale=\[([^\]]*)\]", k).group(1).split(",")])
        out.append((s2, ls, float(re.search(r"noise_level=([\d.e+-]+)", k).group(1))))
    return out


def predict_local_gp(f, kernels, N):
    """Per joint: the exact GP posterior mean on the N nearest rows in the kernel's ARD metric."""
    P = np.empty((len(f.Xte), N_OUTPUTS))
    for j, (s2, ls, noise) in enumerate(kernels):
        Xs, Q = f.Xtr / ls, f.Xte / ls
        tree = cKDTree(Xs)
        for i, q in enumerate(Q):
            _, idx = tree.query(q, N)
            A, y = Xs[idx], f.Ytr[idx, j]
            K = s2 * np.exp(-0.5 * ((A[:, None] - A[None]) ** 2).sum(-1)) + noise * np.eye(N)
            k = s2 * np.exp(-0.5 * ((A - q) ** 2).sum(1))
            P[i, j] = y.mean() + k @ np.linalg.solve(K, y - y.mean())
    return P


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="sarcos_inv_test.csv[.gz]")
    ap.add_argument("--fold", type=int, default=0, help="the fold (default 0, the tuning fold)")
    ap.add_argument("--gpr-peers", help="peers.json of a sarcos_peers.py run with the gpr method")
    a = ap.parse_args()
    f = Fold(load_sarcos(a.data), a.fold, 10, 0)
    A = np.hstack([f.Xtr, np.ones((len(f.Xtr), 1))])
    beta, *_ = np.linalg.lstsq(A, f.Ytr, rcond=None)
    relevance = np.sqrt((beta[:N_INPUTS] ** 2).sum(1))
    variants = [("uniform", lambda: predict_gmr1(f)),
                ("tricube", lambda: predict_gmr1(f, weights="tricube")),
                ("gcv-shared", lambda: predict_gcv(f, False)),
                ("gcv-joint", lambda: predict_gcv(f, True)),
                ("linear-metric", lambda: predict_gmr1(f, relevance / np.sqrt((relevance ** 2).mean()))),
                ("input-groups", lambda: predict_input_groups(f)),
                ("input-groups-own", lambda: predict_input_groups(f, own=True)),
                ("input-groups-loo", lambda: predict_input_groups(f, loo_weights=True)),
                ("input-groups-stack", lambda: predict_input_groups_stacked(f, True)),
                ("input-groups-ls", lambda: predict_input_groups_stacked(f, False))]
    if a.gpr_peers:
        scales = gpr_scales(a.gpr_peers)

        def per_joint_metric():
            P = np.empty((len(f.Xte), N_OUTPUTS))
            for j, s in enumerate(scales):
                P[:, j] = predict_gmr1(f, s / np.sqrt((s ** 2).mean()))[:, j]
            return P
        variants.append(("gpr-metric", per_joint_metric))
        kernels = gpr_kernels(a.gpr_peers)
        variants += [("local-gp-%d" % n, lambda n=n: predict_local_gp(f, kernels, n)) for n in (200, 400)]
    print(f"fold {a.fold}: {len(f.Xtr)} training rows, {len(f.Xte)} test rows; nMSE")
    print("| variant | joint 1 | mean of 7 |\n|---|---|---|")
    for name, run in variants:
        e = nmse(f.sc.y_raw(run()), f.Yte)
        print(f"| {name} | {e[0]:.4f} | {e.mean():.4f} |", flush=True)


if __name__ == "__main__":
    main()
