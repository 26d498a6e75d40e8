#!/usr/bin/env python3
"""Reference local GMR in Python (the algorithm of ILO-GMR with one framing), written the way
explauto's ILO-GMM does it: a scipy cKDTree over the stored inputs, the N nearest neighbours of
the query, a scikit-learn GaussianMixture with M full-covariance components fitted by EM on the
joint [x, y] of those neighbours, then the GMR conditional E[y | x = x_q].

Every dimension is standardized with the statistics of the stored samples (population std),
like ilogmr::Model does internally; EM settings are those ilogmr-sarcos gives ilogmr::Model (defaults: reg_covar
= 1e-4 in standardized units, max 50 iterations, tolerance 1e-3 on the mean log-likelihood).

Also holds the SARCOS helpers shared by tools/py/sarcos_peers.py: loading the CSV, contiguous
folds, fold standardization and nMSE, identical to tools/sarcos/ (C++).

CLI (used by tests/sarcos_test.cpp): predict one test fold of protocol A and write the
predictions (raw torque units, one row per query, 7 columns) as CSV:
  local_gmr.py --data sarcos_inv_test.csv.gz --fold 3 --max-queries 100 --N 200 --M 1 --out p.csv
"""
import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # one BLAS thread: fair timing, no oversubscription

import argparse  # noqa: E402
import gzip  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402
from sklearn.mixture import GaussianMixture  # noqa: E402

N_INPUTS = 21
N_OUTPUTS = 7


def load_sarcos(path):
    """Rows x 28 float64 array from a headerless .csv or .csv.gz."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        data = np.loadtxt(f, delimiter=",", dtype=np.float64)
    if data.ndim != 2 or data.shape[1] != N_INPUTS + N_OUTPUTS:
        raise ValueError(f"{path}: expected 28 columns, got shape {data.shape}")
    return data


def fold_range(n, k, n_folds):
    """Contiguous fold k: rows [k*n/n_folds, (k+1)*n/n_folds) (integer division)."""
    return (k * n) // n_folds, ((k + 1) * n) // n_folds


def split_fold(data, k, n_folds, max_queries=0):
    """(train, test) arrays of fold k; test truncated to its first max_queries rows if > 0."""
    b, e = fold_range(len(data), k, n_folds)
    train = np.vstack([data[:b], data[e:]])
    test = data[b:e]
    if max_queries > 0:
        test = test[:max_queries]
    return train, test


class FoldScaler:
    """Standardizes inputs and outputs with the training fold's mean and population std."""

    def __init__(self, train):
        self.mean = train.mean(axis=0)
        self.std = train.std(axis=0)
        self.std[self.std <= 0] = 1.0

    def x(self, rows):
        return (rows[:, :N_INPUTS] - self.mean[:N_INPUTS]) / self.std[:N_INPUTS]

    def y(self, rows):
        return (rows[:, N_INPUTS:] - self.mean[N_INPUTS:]) / self.std[N_INPUTS:]

    def y_raw(self, y_std):
        return y_std * self.std[N_INPUTS:] + self.mean[N_INPUTS:]


def nmse(pred, truth):
    """Per-column MSE / population variance of the truth."""
    var = truth.var(axis=0)
    var[var <= 0] = 1.0
    return ((pred - truth) ** 2).mean(axis=0) / var


def gmr_conditional(weights, means, covs, xq, dx):
    """E[y | x = xq] of a joint GMM (components over [x, y], x the first dx dimensions)."""
    m = len(weights)
    log_h = np.empty(m)
    cond = np.empty((m, means.shape[1] - dx))
    for k in range(m):
        mx, my = means[k, :dx], means[k, dx:]
        sxx = covs[k][:dx, :dx]
        syx = covs[k][dx:, :dx]
        chol = np.linalg.cholesky(sxx)
        diff = xq - mx
        z = np.linalg.solve(chol, diff)           # L^-1 (x - mu)
        alpha = np.linalg.solve(chol.T, z)        # Sxx^-1 (x - mu)
        log_det = 2.0 * np.log(np.diag(chol)).sum()
        log_h[k] = np.log(weights[k]) - 0.5 * (z @ z + log_det + dx * np.log(2 * np.pi))
        cond[k] = my + syx @ alpha
    log_h -= log_h.max()
    h = np.exp(log_h)
    h /= h.sum()
    return h @ cond


class LocalGMR:
    """Local GMR: kNN in standardized x, GMM on the neighbours' joint [x, y], GMR at the query."""

    def __init__(self, n_neighbors=200, n_components=2, reg_covar=1e-4, max_iter=50, tol=1e-3,
                 seed=0, init="kmeans"):
        self.n_neighbors = n_neighbors
        self.n_components = n_components
        self.reg_covar = reg_covar
        self.max_iter = max_iter
        self.tol = tol
        self.seed = seed
        self.init = init  # sklearn init_params: 'kmeans' (its default) or 'k-means++'

    def fit(self, X, Y):
        """Stores the samples (batch form of repeated inserts) and builds the kd-tree."""
        Z = np.hstack([X, Y]).astype(np.float64)
        self.dx = X.shape[1]
        self.mean = Z.mean(axis=0)
        self.std = Z.std(axis=0)
        self.std[self.std <= 0] = 1.0
        self.Z = (Z - self.mean) / self.std
        self.tree = cKDTree(self.Z[:, :self.dx])
        return self

    def predict_one(self, xq):
        dx = self.dx
        zq = (np.asarray(xq, dtype=np.float64) - self.mean[:dx]) / self.std[:dx]
        k = min(self.n_neighbors, len(self.Z))
        _, idx = self.tree.query(zq, k=k)
        local = self.Z[np.atleast_1d(idx)]
        gmm = GaussianMixture(n_components=self.n_components, covariance_type="full",
                              reg_covar=self.reg_covar, max_iter=self.max_iter, tol=self.tol,
                              init_params=self.init, random_state=self.seed)
        gmm.fit(local)
        y = gmr_conditional(gmm.weights_, gmm.means_, gmm.covariances_, zq, dx)
        return y * self.std[dx:] + self.mean[dx:]

    def predict(self, Xq, progress=None):
        """Predictions (rows of Xq) and wall time per prediction [s]."""
        out = np.empty((len(Xq), len(self.mean) - self.dx))
        times = np.empty(len(Xq))
        for i, xq in enumerate(Xq):
            t0 = time.perf_counter()
            out[i] = self.predict_one(xq)
            times[i] = time.perf_counter() - t0
            if progress is not None:
                progress(i + 1, len(Xq))
        return out, times


def predict_fold(data, fold, n_folds, n_neighbors, n_components, max_queries=0, progress=None, seed=0,
                 init="kmeans", reg_covar=1e-4, tol=1e-3):
    """Protocol A on one fold: standardize with the training fold, fit, predict the test rows.
    Returns (predictions in raw units, test rows, seconds per prediction)."""
    train, test = split_fold(data, fold, n_folds, max_queries)
    sc = FoldScaler(train)
    model = LocalGMR(n_neighbors, n_components, reg_covar=reg_covar, tol=tol, seed=seed, init=init).fit(sc.x(train), sc.y(train))
    pred_std, times = model.predict(sc.x(test), progress)
    return sc.y_raw(pred_std), test, times


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="sarcos_inv_test.csv[.gz]")
    ap.add_argument("--fold", type=int, default=0, help="test fold index (default 0)")
    ap.add_argument("--folds", type=int, default=10, help="number of contiguous folds (default 10)")
    ap.add_argument("--max-queries", type=int, default=0, help="first Q rows of the test fold (0 = all)")
    ap.add_argument("--N", type=int, default=200, help="neighbours (default 200)")
    ap.add_argument("--M", type=int, default=2, help="mixture components (default 2)")
    ap.add_argument("--seed", type=int, default=0, help="sklearn random_state of the EM start (default 0)")
    ap.add_argument("--reg-covar", type=float, default=1e-4,
                    help="added to covariance diagonals, standardized units (default 1e-4)")
    ap.add_argument("--tol", type=float, default=1e-3, help="EM tolerance (default 1e-3)")
    ap.add_argument("--init", default="kmeans", choices=["kmeans", "k-means++"],
                    help="EM start: sklearn k-means (default) or k-means++ seeding (like ilogmr's)")
    ap.add_argument("--out", required=True, help="output CSV of predictions (raw units)")
    a = ap.parse_args()
    data = load_sarcos(a.data)
    pred, test, times = predict_fold(data, a.fold, a.folds, a.N, a.M, a.max_queries, seed=a.seed,
                                     init=a.init, reg_covar=a.reg_covar, tol=a.tol)
    np.savetxt(a.out, pred, delimiter=",", fmt="%.17g")
    err = nmse(pred, test[:, N_INPUTS:])
    print(f"local_gmr: fold {a.fold}, {len(test)} queries, N={a.N} M={a.M}, "
          f"{1e3 * times.mean():.2f} ms/predict, nMSE " + " ".join(f"{e:.4f}" for e in err),
          file=sys.stderr)


if __name__ == "__main__":
    main()
