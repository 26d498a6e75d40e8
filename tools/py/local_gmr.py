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
from scipy.linalg import solve_triangular  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402
from scipy.stats import chi2  # noqa: E402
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


# ---------------------------------------------------------------------------------------------
# ilogmr's algorithm itself (src/ilogmr/gmm.cpp, gmr.cpp, model.cpp, local_model.cpp), step for
# step in NumPy, for tools/bench-peers: the same standardization (population statistics, the
# 1e-9 constant-dimension rule), the same neighbour sets (sorted by stored row), the same
# SplitMix64 k-means++ seeding, Lloyd passes and hard M-step, the same EM (E-step, then the
# tolerance test, then the M-step; the caps; the 1e-8 n mass floor; the factorization's diagonal
# boosts), the GMR through the Cholesky factor, E_f, its memory and the weights, and the blend.
# A cold start on every call (ilogmr's warm start off): each call's mixture is independent of the
# previous calls. The results differ from ilogmr's in the last bits only (summation order).

_MASK64 = (1 << 64) - 1
_LOG2PI = 1.8378770664093454835606594728112


class SplitMix64:
    """ilogmr::SplitMix64 (src/ilogmr/gmm.hpp)."""

    def __init__(self, seed):
        self.s = seed & _MASK64

    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & _MASK64
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return z ^ (z >> 31)

    def uniform(self):
        return float(self.next() >> 11) * 2.0 ** -53


def standardization_scale(mean, var):
    """ilogmr::standardization_scale per dimension (var: population variance)."""
    sd = np.sqrt(np.where(var > 0, var, 0.0))
    return np.where((sd > 1e-9 * (1.0 + np.abs(mean))) & np.isfinite(sd), sd, 1.0)


class ExactGmm:
    """ilogmr::Gmm: weights, means (m x d), covariances, Cholesky factors and their inverses."""

    def __init__(self, d, m):
        self.w = np.zeros(m)
        self.active = np.zeros(m, bool)
        self.mu = np.zeros((m, d))
        self.cov = np.zeros((m, d, d))
        self.L = np.zeros((m, d, d))
        self.P = np.zeros((m, d, d))
        self.hld = np.zeros(m)

    def factorize(self, k, reg):
        """Gmm::factorize: Cholesky with growing diagonal boosts (8 tries), L^-1."""
        d = self.cov.shape[1]
        boost, step = 0.0, max(reg, 1e-10)
        for _ in range(8):
            c = self.cov[k] + boost * np.eye(d) if boost > 0 else self.cov[k]
            try:
                L = np.linalg.cholesky(c)
            except np.linalg.LinAlgError:
                L = None
            if L is not None:
                h = np.log(np.diag(L)).sum()
                if np.isfinite(h):
                    if boost > 0:
                        self.cov[k] = c
                    self.L[k], self.hld[k] = L, h
                    self.P[k] = solve_triangular(L, np.eye(d), lower=True)
                    return bool(np.isfinite(self.P[k]).all())
            boost = step if boost == 0.0 else boost * 100.0
        return False

    def factorize_all(self, reg):
        for k in np.flatnonzero(self.active):
            if not self.factorize(k, reg):
                self.active[k], self.w[k] = False, 0.0
        if not self.active.any():
            return False
        total = self.w[self.active].sum()
        if not total > 0:
            return False
        self.w /= total
        return True

    def finite(self):
        a = self.active
        return bool(a.any() and (self.w[a] > 0).all() and np.isfinite(self.w[a]).all()
                    and np.isfinite(self.mu[a]).all() and np.isfinite(self.cov[a]).all())


def _m_step(Z, resp, reg, g):
    """m_step_points: Z n x d, resp n x m."""
    n, d = Z.shape
    for k in np.flatnonzero(g.active):
        r = resp[:, k]
        nk = r.sum()
        if not nk > 1e-8 * n:
            g.active[k], g.w[k] = False, 0.0
            continue
        g.w[k] = nk
        g.mu[k] = r @ Z / nk
        c = (Z - g.mu[k]) * np.sqrt(r)[:, None]
        g.cov[k] = c.T @ c / nk + reg * np.eye(d)
    g.w[g.active] /= g.w[g.active].sum()


def _e_step(Z, g):
    """e_step_points: responsibilities (n x m) and the mean log-likelihood."""
    n, d = Z.shape
    logp = np.full((n, len(g.w)), -np.inf)
    for k in np.flatnonzero(g.active):
        u = Z @ g.P[k].T - g.P[k] @ g.mu[k]
        logp[:, k] = -0.5 * d * _LOG2PI + np.log(g.w[k]) - g.hld[k] - 0.5 * (u * u).sum(1)
    lse = logp[:, g.active].max(1)
    resp = np.zeros_like(logp)
    a = g.active
    resp[:, a] = np.exp(np.maximum(logp[:, a] - lse[:, None], -700.0))
    s = resp.sum(1)
    resp /= s[:, None]
    return resp, float((lse + np.log(s)).mean())


def _kmeans_init(Z, m, seed, kiters, reg):
    """kmeans_init: SplitMix64 k-means++ seeding, Lloyd passes, one hard M-step."""
    n, d = Z.shape
    rng = SplitMix64(seed)
    centers = np.empty((m, d))
    centers[0] = Z[rng.next() % n]
    d2 = ((Z - centers[0]) ** 2).sum(1)
    for c in range(1, m):
        total = d2.sum()
        pick = 0
        if total > 0 and np.isfinite(total):
            u = rng.uniform() * total
            hit = np.flatnonzero((np.cumsum(d2) > u) & (d2 > 0))
            pick = hit[0] if len(hit) else n - 1
        centers[c] = Z[pick]
        d2 = np.minimum(d2, ((Z - centers[c]) ** 2).sum(1))
    assign = None
    for it in range(kiters + 1):
        dist = ((Z[:, None, :] - centers[None, :, :]) ** 2).sum(2)
        new = dist.argmin(1)  # ties to the lower centre
        changed = assign is None or (new != assign).any()
        assign = new
        if it == kiters or not changed:
            break
        for c in range(m):
            if (assign == c).any():
                centers[c] = Z[assign == c].mean(0)
    g = ExactGmm(d, m)
    cnt = np.bincount(assign, minlength=m)
    g.active = cnt > 0
    resp = np.zeros((n, m))
    resp[np.arange(n), assign] = 1.0
    _m_step(Z, resp, reg, g)
    small = (cnt > 0) & (cnt <= d)
    if small.any():
        gvar = ((Z - Z.mean(0)) ** 2).sum(0) / n
        for k in np.flatnonzero(small):
            g.cov[k] = np.diag(gvar + reg)
    return g


def fit_gmm_cold(Z, m, cap, tol, kiters, reg, seed):
    """fit_gmm without a warm start on the points Z (n x d): the mixture, or None (not valid)."""
    g = _kmeans_init(Z, m, seed, kiters, reg)
    if not g.factorize_all(reg):
        return None
    prev, it, ok = -np.inf, 0, False
    while True:
        resp, ll = _e_step(Z, g)
        if not np.isfinite(ll):
            break
        if it > 0 and ll - prev < tol:
            ok = True
            break
        prev = ll
        _m_step(Z, resp, reg, g)
        it += 1
        if not g.factorize_all(reg):
            break
        if it >= cap:
            ok = True
            break
    return g if ok and g.finite() else None


def gmr_exact(g, X, dx, dy, cap=0.0):
    """gmr_predict / gmr_predict_fitted at the rows of X (n x >= dx): E[y | x] through each
    component's Cholesky factor, u = L_xx^-1 (x - mu_x), E_k = mu_y + L_yx u (n x dy); cap > 0:
    E_k at u scaled down to norm <= cap (Options::bounded_extrapolation), the weights at u."""
    y0 = g.mu.shape[1] - dy
    act = np.flatnonzero(g.active)
    logh = np.empty((len(X), len(act)))
    ek = np.empty((len(act), len(X), dy))
    for j, k in enumerate(act):
        L = g.L[k]
        u = (X[:, :dx] - g.mu[k, :dx]) @ g.P[k][:dx, :dx].T
        logh[:, j] = np.log(g.w[k]) - np.log(np.diag(L)[:dx]).sum() - 0.5 * (u * u).sum(1)
        if cap > 0:
            un = np.sqrt((u * u).sum(1))
            u = u * np.where(un > cap, cap / np.where(un > 0, un, 1.0), 1.0)[:, None]
        ek[j] = g.mu[k, y0:] + u @ L[y0:, :dx].T
    h = np.exp(np.maximum(logh - logh.max(1, keepdims=True), -700.0))
    h /= h.sum(1, keepdims=True)
    return np.einsum("nk,knj->nj", h, ek)


def mean_angle_error(pred, targ, min_norm):
    """ilogmr::mean_angle_error (Kahan's 2 atan2(|u - v|, |u + v|)); pi/2 when nothing counts."""
    tt, pp = (targ ** 2).sum(1), (pred ** 2).sum(1)
    keep = tt > min_norm ** 2
    if not keep.any():
        return np.pi / 2
    p, t = pred[keep], targ[keep]
    ip = 1.0 / np.sqrt(np.where(pp[keep] > 0, pp[keep], 1.0))
    u, v = p * ip[:, None], t / np.sqrt(tt[keep])[:, None]
    a = 2.0 * np.arctan2(np.sqrt(((u - v) ** 2).sum(1)), np.sqrt(((u + v) ** 2).sum(1)))
    return float(np.where(pp[keep] > 0, a, np.pi / 2).mean())


class ExactModel:
    """ilogmr::Model::predict with warm start off (Options' fields by name in cfg, a dict of
    strings as ilogmr-bench --export writes them), on the stored joint rows `train` (n x sd+od)."""

    def __init__(self, train, cfg):
        self.sd, self.od = int(cfg["state_dim"]), int(cfg["output_dim"])
        self.N, self.M = int(cfg["N"]), int(cfg["M"])
        self.cap, self.tol = int(cfg["em_max_iterations"]), float(cfg["em_tolerance"])
        self.kiters, self.reg = int(cfg["kmeans_iterations"]), float(cfg["covariance_regularization"])
        self.seed = int(cfg["seed"])
        self.memory_len, self.floor = int(cfg["framing_error_memory"]), float(cfg["framing_error_floor"])
        self.error_every = int(cfg.get("framing_error_every", "1"))
        self.power = float(cfg["framing_weight_power"])
        framings = [[int(v) for v in f.split(",")] for f in cfg["framings"].split(";")]
        if cfg.get("conditioning", "own") != "own":
            raise ValueError("ExactModel: only Conditioning::kFramingOwnDims")
        sd, od = self.sd, self.od
        self.train = np.asarray(train, dtype=np.float64)
        self.mean = self.train.mean(0)
        self.scale = standardization_scale(self.mean, self.train.var(0))
        for g, key in ((slice(0, sd), "state_unit"), (slice(sd, sd + od), "output_unit")):
            unit = float(cfg.get(key, "0"))  # Options::state_unit / output_unit: a fixed scale
            if unit > 0:
                self.scale[g] = unit
        self.Z = (self.train - self.mean) / self.scale
        shared = [v for v in framings[0] if all(v in f for f in framings)] if len(framings) > 1 else []
        self.fr = []
        for f in framings:
            own = [v for v in f if v not in shared]
            perm = own + [v for v in range(sd) if v not in own] + list(range(sd, sd + od))
            self.fr.append((cKDTree(self.Z[:, f]), f, len(own), np.array(perm)))
        self.want_error = len(framings) > 1 or cfg.get("compute_single_framing_error", "0") == "1"
        self.min_norm = 1e-3 * np.sqrt((self.scale[sd:] ** 2 + self.mean[sd:] ** 2).sum())
        self.mem = [[0, 0.0] for _ in framings]  # Options::framing_error_memory: count, running mean
        # Options::goal_consistency: each row's demonstration (ilogmr-bench inserts demo_samples rows
        # per id; 0: one demonstration) and each demonstration's last row, its goal
        self.goal = cfg.get("goal_consistency", "0") == "1"
        self.goal_floor = float(cfg.get("framing_goal_floor", "0.01"))
        per = int(cfg.get("demo_samples", "0")) or len(self.train)
        self.demo = np.arange(len(self.train)) // per
        self.goal_row = np.minimum((self.demo + 1) * per, len(self.train)) - 1
        # Options::context_radius: local sets only from rows whose context (the dims in every
        # framing) lies within the radius of the query's, raw units; ungated when fewer than N do
        self.radius = float(cfg.get("context_radius", "0"))
        self.stable_end = cfg.get("stable_end", "0") == "1"  # Options::stable_end
        self.path_attraction = cfg.get("path_attraction", "0") == "1"  # Options::path_attraction
        self.speed_cap = cfg.get("local_speed_cap", "0") == "1"  # Options::local_speed_cap
        self.bounded = cfg.get("bounded_extrapolation", "0") == "1"  # Options::bounded_extrapolation
        self.context = shared if self.radius > 0 else []

    def _framing(self, i, zq):
        """Steps i-vi for framing i: (prediction in raw units, weight) or None."""
        tree, f, dx, perm = self.fr[i]
        sd, od = self.sd, self.od
        rows = self._local_rows(tree, f, zq)
        local = self.Z[rows][:, perm]
        g = fit_gmm_cold(local, self.M, self.cap, self.tol, self.kiters, self.reg, self.seed)
        if g is None:
            return None
        cap = np.sqrt(chi2.ppf(0.95, dx)) if self.bounded else 0.0  # the 95 % ellipsoid's radius
        y = gmr_exact(g, zq[perm[:dx]][None, :], dx, od, cap)[0] * self.scale[sd:] + self.mean[sd:]
        if self.path_attraction and dx == od:
            y = self._path_attraction(perm[:dx], rows, y)
        if self.stable_end and dx == od:
            y = self._stable_end(perm[:dx], rows, y)
        if self.speed_cap:  # Options::local_speed_cap: at most the fastest local sample
            top = np.sqrt((self.train[rows, sd:] ** 2).sum(1).max())
            if y @ y > top * top:
                y = y * (top / np.sqrt(y @ y))
        if not self.want_error:
            return y, 1.0, rows
        # E_f at every framing_error_every-th local point in store order (Options::framing_error_every)
        ev = self.error_every
        pred = gmr_exact(g, local[::ev], dx, od) * self.scale[sd:] + self.mean[sd:]
        e = mean_angle_error(pred, self.train[rows[::ev], sd:], self.min_norm)
        m = self.mem[i]
        if self.memory_len > 0 and np.isfinite(e):
            m[0] = min(m[0] + 1, self.memory_len)
            m[1] += (e - m[1]) / m[0]
            e = m[1]
        w = 1.0 / (self.floor + e) if self.power == 1.0 else (self.floor + e) ** -self.power
        return (y, w, rows) if np.isfinite(w) and np.isfinite(y[0]) else None

    def _local_rows(self, tree, f, zq):
        """The framing's local set (rows in row order): the N nearest in its dims but the context's,
        standardized, among the rows the context gate admits; the N nearest in all its dims when the
        gate admits fewer than N."""
        k = min(self.N, len(self.Z))
        if self.context:
            q = self._xq[self.context]
            near = np.flatnonzero(((self.train[:, self.context] - q) ** 2).sum(1) <= self.radius ** 2)
            if len(near) >= k:  # the gate matches the context: the metric is the framing's other dims
                own = [v for v in f if v not in self.context]
                d = ((self.Z[near][:, own] - zq[own]) ** 2).sum(1)
                return np.sort(near[np.lexsort((near, d))[:k]])
        _, idx = tree.query(zq[f], k=k)
        return np.sort(np.atleast_1d(idx))  # ilogmr fits its local set in row order

    def _path_attraction(self, own, rows, y):
        """Options::path_attraction: p = the mean of the 8 local rows nearest x_q in the own dims (raw;
        the smallest (distance, row) pairs) among those moving with y (y_i . y > 0), s = the local
        rows' RMS spread there; y minus (|y| / max(s, |c|)) times c, the part of e = x_q - p across y."""
        X = self.train[rows][:, own]
        with_y = np.flatnonzero(self.train[rows, self.sd:] @ y > 0)
        if len(with_y) < 8:
            return y
        d = ((X[with_y] - self._xq[own]) ** 2).sum(1)
        p = X[with_y[np.lexsort((rows[with_y], d))[:8]]].mean(0)
        s = np.sqrt(np.maximum(0.0, (X * X).mean(0) - X.mean(0) ** 2).sum())
        yy = y @ y
        if not (s > 0 and np.isfinite(s) and yy > 0 and np.isfinite(yy)):
            return y
        e = self._xq[own] - p
        c = e - (e @ y) / yy * y
        return y - np.sqrt(yy) / max(s, np.sqrt(c @ c)) * c  # the pull stays |y| past one spread

    def _stable_end(self, own, rows, y):
        """Options::stable_end: where >= 90 % of sum |e_i . y_i| (e_i = x_i - its demonstration's
        goal, in the conditioning dims) is approach, y is held to e . y <= -rate |e|^2 (e = x_q - mean
        goal, rate = sum(-e_i . y_i) / sum |e_i|^2): an approaching y sped up along itself to rate |e|
        (the demonstrated approach speed from there), at most to the fastest local sample; a
        receding one moved along e just enough."""
        goals = self.train[self.goal_row[rows]][:, own]
        e = self.train[rows][:, own] - goals
        ey = (e * self.train[rows, self.sd:]).sum(1)
        total, ee = np.abs(ey).sum(), (e * e).sum()
        if not (total > 0) or np.maximum(0.0, -ey).sum() < 0.9 * total or not (-ey.sum() > 0) or not (ee > 0):
            return y
        rate = -ey.sum() / ee
        eq = self._xq[own] - goals.sum(0) / len(rows)
        excess = eq @ y + rate * (eq @ eq)
        if not ((eq @ eq) > 0 and excess > 0 and np.isfinite(excess)):
            return y
        if eq @ y < 0:
            vmax = np.sqrt((self.train[rows, self.sd:] ** 2).sum(1).max())
            return y * max(1.0, min(rate * np.sqrt(eq @ eq), vmax) / np.sqrt(y @ y))
        return y - excess / (eq @ eq) * eq

    def _goal_spread(self, i, pooled):
        """s_f: the RMS spread, in framing i's conditioning dimensions (raw / one unit for every
        framing: the RMS scale of all framings' conditioning dimensions), of the goals of the pooled
        local rows (every usable framing's local set, a row in two sets counting twice): every
        framing is judged on the same demonstrations."""
        _, _, dx, perm = self.fr[i]
        unit = np.sqrt(np.mean(np.concatenate([self.scale[p[:d]] ** 2 for _, _, d, p in self.fr])))
        g = self.train[self.goal_row[pooled]][:, perm[:dx]] / unit
        return float(np.sqrt(((g - g.mean(0)) ** 2).sum() / len(pooled)))

    def predict_one(self, xq):
        self._xq = np.asarray(xq, dtype=np.float64)
        zq = (self._xq - self.mean[:self.sd]) / self.scale[:self.sd]
        out = [self._framing(i, zq) for i in range(len(self.fr))]
        res = [r for r in out if r is not None]
        if not res:
            return np.full(self.od, np.nan)
        w = np.array([r[1] for r in res])
        if self.want_error and self.goal:
            pooled = np.concatenate([r[2] for r in res])
            if (self.demo[pooled] != self.demo[pooled[0]]).any():  # else no evidence of agreement
                s = [self._goal_spread(i, pooled) for i, r in enumerate(out) if r is not None]
                w = w / (self.goal_floor + np.array(s)) ** 2
        w /= w.sum()
        return sum(wi * r[0] for wi, r in zip(w, res))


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
