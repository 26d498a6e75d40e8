#!/usr/bin/env python3
"""SARCOS peers for ilogmr-sarcos --peers: the regression methods ILO-GMR is compared with, run on
the same contiguous folds and the same fold standardization as tools/sarcos (protocol A).

Methods (one row each in DIR/peers.tsv and DIR/peers.json):
  linear    ordinary least squares with a bias, all 7 torques at once
  knn       k-NN regression (distance weights) in standardized inputs; k picked on the tuning fold
  gpr       scikit-learn GPR per joint, kernel C * RBF(ARD, 21 length scales) + WhiteKernel;
            hyperparameters by marginal likelihood on the tuning fold's whole training set
            (gpr_ard.py, started from the optimum on 500 of its rows), then every fold fits that
            kernel on its whole training set (--gpr-opt-rows / --gpr-fit-rows subsample either;
            the row counts and the optimisation's time are stated in the table)
  nu-svr    scikit-learn NuSVR (RBF, gamma='scale', nu=0.5), one per joint; C picked on the tuning fold
  gmr       global GMR with the gmr package: a GMM over the joint [x, y] of all training rows
            (EM, k-means++ init), E[y|x] by conditioning; K picked on the tuning fold
  local-gmr the Python reference local GMR (tools/py/local_gmr.py) at each --local N:M; its
            predictions go to DIR/local_gmr_N<N>_M<M>.csv (test rows of the folds, in order)
  bindings  ilogmr itself through its Python bindings (src/python) at the first --local N:M, with
            the C++ rows' options (--reg-covar, --tol, --em-max-iterations): not a peer, the cost
            of the call boundary (ms_single: one model.predict(row) call from Python, the same
            statistic as the C++ row's ms/predict; ms_batch: model.predict_batch per row)

The tuning fold is the first of --folds (fold 0 in a full run); choices minimise the mean nMSE
over the 7 joints on that fold, and are then evaluated on every fold, as ILO-GMR's grid is.
Timing: ms_single is the median wall time of one predict() on a single row (50 rows of the
tuning fold); ms_batch is the predict time of whole test folds divided by their rows. BLAS and
OpenMP are limited to one thread (set OMP_NUM_THREADS to override); --jobs parallelises the
per-joint fits only, never a timed prediction.
"""
import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from local_gmr import (N_INPUTS, N_OUTPUTS, FoldScaler, LocalGMR, fold_range,  # noqa: E402
                       load_sarcos, nmse, split_fold)

T0 = time.time()


def log(msg):
    print(f"[peers {time.time() - T0:6.1f}s] {msg}", file=sys.stderr, flush=True)


def single_row_ms(predict, X, rows=50):
    """Median [ms] of predict() on one row, over the first `rows` rows of X."""
    t = []
    for i in range(min(rows, len(X))):
        t0 = time.perf_counter()
        predict(X[i:i + 1])
        t.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(t))


class Fold:
    """One contiguous fold, standardized with its training rows."""

    def __init__(self, data, k, n_folds, max_queries):
        self.k = k
        self.range = fold_range(len(data), k, n_folds)
        train, test = split_fold(data, k, n_folds, max_queries)
        self.sc = FoldScaler(train)
        self.Xtr, self.Ytr = self.sc.x(train), self.sc.y(train)
        self.Xte, self.Yte = self.sc.x(test), test[:, N_INPUTS:]


# ---- methods: each is make(params) -> object with fit(X, Y) and predict(X) in standardized units

class Linear:
    def fit(self, X, Y):
        A = np.hstack([X, np.ones((len(X), 1))])
        self.W, *_ = np.linalg.lstsq(A, Y, rcond=None)
        return self

    def predict(self, X):
        return np.hstack([X, np.ones((len(X), 1))]) @ self.W


class Knn:
    def __init__(self, k):
        from sklearn.neighbors import KNeighborsRegressor
        self.m = KNeighborsRegressor(n_neighbors=k, weights="distance")

    def fit(self, X, Y):
        self.m.fit(X, Y)
        return self

    def predict(self, X):
        return self.m.predict(X)


def _fit_one(make, X, y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return make().fit(X, y)


class PerJoint:
    """One single-output model per joint; the fits run in parallel (joblib), predictions do not."""

    def __init__(self, make, jobs):
        self.make, self.jobs = make, jobs

    def fit(self, X, Y):
        from joblib import Parallel, delayed
        self.models = Parallel(n_jobs=self.jobs)(
            delayed(_fit_one)(self.make[j] if isinstance(self.make, list) else self.make, X, Y[:, j])
            for j in range(Y.shape[1]))
        return self

    def predict(self, X):
        return np.column_stack([m.predict(X) for m in self.models])


class Svr(PerJoint):
    def __init__(self, C, jobs):
        from sklearn.svm import NuSVR
        super().__init__(lambda: NuSVR(nu=0.5, C=C, kernel="rbf", gamma="scale"), jobs)


class GlobalGmr:
    def __init__(self, K, seed=0):
        self.K, self.seed = K, seed

    def fit(self, X, Y):
        from gmr import GMM
        self.g = GMM(n_components=self.K, random_state=np.random.RandomState(self.seed))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.g.from_samples(np.hstack([X, Y]), n_iter=100, init_params="kmeans++")
        self.idx = np.arange(X.shape[1])
        return self

    def predict(self, X):
        return self.g.predict(self.idx, X)


def gpr_kernel(dim):
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
    return (ConstantKernel(1.0, (1e-3, 1e3)) * RBF(np.full(dim, 3.0), (1e-2, 1e4))
            + WhiteKernel(1e-2, (1e-6, 1.0)))


class FixedGpr:
    """GPR with given kernel hyperparameters, fitted on a random subsample of the rows."""

    def __init__(self, kernel, subsample, seed):
        self.kernel, self.subsample, self.seed = kernel, subsample, seed

    def fit(self, X, y):
        from sklearn.gaussian_process import GaussianProcessRegressor
        rng = np.random.default_rng(self.seed)
        idx = rng.choice(len(X), min(self.subsample, len(X)), replace=False)
        self.m = GaussianProcessRegressor(self.kernel, optimizer=None).fit(X[idx], y[idx])
        return self

    def predict(self, X):
        return self.m.predict(X)


def _opt_gpr(X, y, warm_rows):
    """log hyperparameters by marginal likelihood on (X, y), from the optimum on warm_rows of them."""
    import gpr_ard
    theta = np.log(np.r_[1.0, np.full(X.shape[1], 3.0), 1e-2])  # gpr_kernel's initial values
    bounds = [(1e-3, 1e3)] + [(1e-2, 1e4)] * X.shape[1] + [(1e-6, 1.0)]
    t0 = time.process_time()
    if warm_rows < len(X):
        sub = np.random.default_rng(2).choice(len(X), warm_rows, replace=False)
        theta, _ = gpr_ard.optimise(X[sub], y[sub], theta, bounds)
    theta, r = gpr_ard.optimise(X, y, theta, bounds)
    return gpr_ard.kernel_of(theta, X.shape[1]), time.process_time() - t0, int(r.nit)


# ---- evaluation

def evaluate(name, params, note, make, folds, keep_predictions=False):
    """Fits make() on each fold; returns the result dict (nMSE per joint, averaged over folds)."""
    per_fold, fit_s, pred_s, n_pred, preds = [], 0.0, 0.0, 0, []
    ms_single = None
    for f in folds:
        t0 = time.perf_counter()
        model = make().fit(f.Xtr, f.Ytr)
        fit_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        p = f.sc.y_raw(model.predict(f.Xte))
        pred_s += time.perf_counter() - t0
        n_pred += len(f.Xte)
        if ms_single is None:
            ms_single = single_row_ms(model.predict, f.Xte)
        per_fold.append(nmse(p, f.Yte).tolist())
        if keep_predictions:
            preds.append(p)
    res = {"method": name, "params": params, "note": note,
           "nmse": np.mean(per_fold, axis=0).tolist(), "nmse_per_fold": per_fold,
           "ms_single": ms_single, "ms_batch": 1e3 * pred_s / max(n_pred, 1),
           "fit_s": fit_s, "queries": n_pred}
    log(f"{name:9s} {params:28s} nMSE j1 {res['nmse'][0]:.4f}, mean {np.mean(res['nmse']):.4f}, "
        f"{res['ms_single']:.3f} ms/predict (single row)")
    return (res, preds) if keep_predictions else res


def tune(name, grid, make_for, fold):
    """Grid value minimising the 7-joint mean nMSE on the tuning fold."""
    best, best_err = None, np.inf
    for v in grid:
        model = make_for(v)().fit(fold.Xtr, fold.Ytr)
        err = float(np.mean(nmse(fold.sc.y_raw(model.predict(fold.Xte)), fold.Yte)))
        log(f"tune {name} {v}: mean nMSE {err:.4f} on fold {fold.k}")
        if err < best_err:
            best, best_err = v, err
    return best


def run_gpr(a, tf, folds):
    """GPR per joint: hyperparameters on the tuning fold's training rows, then every fold's fit."""
    opt_rows = a.gpr_opt_rows or len(tf.Xtr)
    fit_rows = a.gpr_fit_rows or max(len(f.Xtr) for f in folds)
    if a.quick:
        opt_rows, fit_rows = min(opt_rows, 200), min(fit_rows, 500)
    sub = np.random.default_rng(1).choice(len(tf.Xtr), min(opt_rows, len(tf.Xtr)), replace=False)
    from joblib import Parallel, delayed
    log(f"gpr: optimising 7 ARD kernels on {len(sub)} rows of fold {tf.k}'s training set"
        + (" (minutes per joint)" if len(sub) > 1000 else ""))
    fits = Parallel(n_jobs=a.jobs)(delayed(_opt_gpr)(tf.Xtr[sub], tf.Ytr[sub, j], min(500, len(sub)))
                                   for j in range(N_OUTPUTS))
    kernels = [k for k, _, _ in fits]
    opt_s = sum(s for _, s, _ in fits)
    rows = "its whole training set" if fit_rows >= max(len(f.Xtr) for f in folds) else f"{fit_rows} random training rows"
    note = (f"hyperparameters by ML on {len(sub)} rows of fold {tf.k}'s training set "
            f"({opt_s / 60:.0f} CPU-min for the 7 joints); each fold fits on {rows}")
    res = evaluate("gpr", "ARD RBF + white, per joint", note,
                   lambda: PerJoint([(lambda kk=kk: FixedGpr(kk, fit_rows, 0)) for kk in kernels], a.jobs),
                   folds)
    res["kernels"] = [str(kk) for kk in kernels]
    res["gpr_opt_rows"], res["gpr_fit_rows"] = len(sub), fit_rows
    res["gpr_opt_s"], res["gpr_opt_iterations"] = [s for _, s, _ in fits], [n for _, _, n in fits]
    return res


def run_local(data, folds, N, M, out_dir, reg_covar, tol):
    per_fold, times, preds = [], [], []
    total = sum(len(f.Xte) for f in folds)
    done = 0
    for f in folds:
        model = LocalGMR(N, M, reg_covar=reg_covar, tol=tol).fit(f.Xtr, f.Ytr)

        def prog(i, n):
            if i == n or i % 50 == 0:
                print(f"\r[peers] local-gmr N={N} M={M}: {done + i}/{total} queries",
                      end="", file=sys.stderr, flush=True)
        p, t = model.predict(f.Xte, prog)
        done += len(f.Xte)
        p = f.sc.y_raw(p)
        per_fold.append(nmse(p, f.Yte).tolist())
        times.append(t)
        preds.append(p)
    print("", file=sys.stderr)
    t = np.concatenate(times)
    path = os.path.join(out_dir, f"local_gmr_N{N}_M{M}.csv")
    np.savetxt(path, np.vstack(preds), delimiter=",", fmt="%.17g")
    res = {"method": "local-gmr", "params": f"N={N} M={M}",
           "note": f"sklearn GaussianMixture + scipy cKDTree, one query at a time; reg_covar={reg_covar:g}, tol={tol:g}",
           "N": N, "M": M, "nmse": np.mean(per_fold, axis=0).tolist(), "nmse_per_fold": per_fold,
           "ms_single": 1e3 * float(np.median(t)), "ms_batch": 1e3 * float(t.mean()),
           "ms_p99": 1e3 * float(np.percentile(t, 99)), "fit_s": 0.0, "queries": int(len(t)),
           "predictions_csv": os.path.basename(path)}
    log(f"local-gmr N={N} M={M}: nMSE j1 {res['nmse'][0]:.4f}, {res['ms_single']:.2f} ms/predict")
    return res


def import_bindings():
    """The module `ilogmr` of the bindings; PYTHONPATH=build/gen/python puts the LCM types' package
    of the same name first: skip the folders that hold that package. None if not installed."""
    import importlib
    try:
        mod = importlib.import_module("ilogmr")
        if hasattr(mod, "Model"):
            return mod
        sys.modules.pop("ilogmr", None)
        saved = sys.path[:]
        sys.path = [p for p in sys.path if not os.path.isfile(os.path.join(p or ".", "ilogmr", "__init__.py"))]
        try:
            mod = importlib.import_module("ilogmr")
        finally:
            sys.path = saved
        return mod if hasattr(mod, "Model") else None
    except ImportError:
        return None


def run_bindings(ilogmr, folds, N, M, reg_covar, tol, em_iterations):
    per_fold, single, batch_s, n = [], [], 0.0, 0
    for f in folds:
        opt = ilogmr.Options(state_dim=N_INPUTS, output_dim=N_OUTPUTS, num_neighbors=N, num_components=M,
                             covariance_regularization=reg_covar, em_tolerance=tol,
                             em_max_iterations=em_iterations, capacity=len(f.Xtr) + 16)
        model = ilogmr.Model(opt)
        model.insert_batch(f.Xtr, f.Ytr)
        p = np.empty((len(f.Xte), N_OUTPUTS))
        for i, x in enumerate(f.Xte):  # one call per row, timed from Python, as the C++ row is
            t0 = time.perf_counter()
            p[i] = model.predict(x).mean
            single.append(time.perf_counter() - t0)
        again = ilogmr.Model(opt)  # the same predictions through predict_batch (one call per fold)
        again.insert_batch(f.Xtr, f.Ytr)
        t0 = time.perf_counter()
        pb = again.predict_batch(f.Xte)
        batch_s += time.perf_counter() - t0
        n += len(f.Xte)
        if not np.array_equal(p, pb):
            raise SystemExit("sarcos_peers: bindings: predict and predict_batch disagree")
        per_fold.append(nmse(f.sc.y_raw(p), f.Yte).tolist())
    t = np.array(single)
    res = {"method": "bindings", "params": f"N={N} M={M}",
           "note": "ilogmr through Python (src/python), not a peer: ms/predict of one model.predict(row) call; "
                   f"mean {1e3 * float(t.mean()):.3f} ms per call, {1e3 * batch_s / max(n, 1):.3f} ms per row "
                   "through predict_batch (the same predictions)",
           "N": N, "M": M, "nmse": np.mean(per_fold, axis=0).tolist(), "nmse_per_fold": per_fold,
           "ms_single": 1e3 * float(np.median(t)), "ms_batch": 1e3 * batch_s / max(n, 1),
           "ms_p99": 1e3 * float(np.percentile(t, 99)), "fit_s": 0.0, "queries": int(n)}
    log(f"bindings N={N} M={M}: nMSE j1 {res['nmse'][0]:.4f}, {res['ms_single']:.3f} ms/predict from Python")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="sarcos_inv_test.csv[.gz]")
    ap.add_argument("--out", required=True, help="output folder (peers.json, peers.tsv, *.csv)")
    ap.add_argument("--n-folds", type=int, default=10, help="contiguous folds (default 10)")
    ap.add_argument("--folds", default="", help="comma-separated folds to run (default all); "
                    "the first is the tuning fold")
    ap.add_argument("--max-queries", type=int, default=0, help="first Q test rows per fold (0 = all)")
    ap.add_argument("--local", default="200:2", help="local GMR configs N:M, comma-separated")
    ap.add_argument("--reg-covar", type=float, default=1e-4,
                    help="local GMR: added to covariance diagonals, standardized units (default 1e-4)")
    ap.add_argument("--tol", type=float, default=1e-3, help="local GMR: EM tolerance (default 1e-3)")
    ap.add_argument("--em-max-iterations", type=int, default=50,
                    help="bindings: Options::em_max_iterations (default 50, ilogmr-sarcos's)")
    ap.add_argument("--methods", default="linear,knn,gpr,nu-svr,gmr,local-gmr,bindings",
                    help="methods to run, comma-separated")
    ap.add_argument("--gpr-opt-rows", type=int, default=0,
                    help="rows of the tuning fold's training set for the GPR hyperparameters (default 0: all)")
    ap.add_argument("--gpr-fit-rows", type=int, default=0,
                    help="training rows per fold for the fixed-kernel GPR (default 0: all)")
    ap.add_argument("--quick", action="store_true",
                    help="small grids and GPR subsamples (for tests)")
    ap.add_argument("--jobs", type=int, default=2, help="parallel per-joint fits (default 2)")
    a = ap.parse_args()

    os.makedirs(a.out, exist_ok=True)
    data = load_sarcos(a.data)
    fold_ids = [int(s) for s in a.folds.split(",") if s] or list(range(a.n_folds))
    folds = [Fold(data, k, a.n_folds, a.max_queries) for k in fold_ids]
    tf = folds[0]
    methods = set(a.methods.split(","))
    results = []
    log(f"{len(data)} rows, folds {fold_ids}, {sum(len(f.Xte) for f in folds)} queries")

    if "linear" in methods:
        results.append(evaluate("linear", "least squares + bias", "", Linear, folds))
    if "knn" in methods:
        k = tune("knn", [2, 5, 10] if a.quick else [1, 2, 5, 10, 20], lambda k: lambda: Knn(k), tf)
        results.append(evaluate("knn", f"k={k} (distance weights)", f"k tuned on fold {tf.k}",
                                lambda: Knn(k), folds))
    if "gpr" in methods:
        results.append(run_gpr(a, tf, folds))
    if "nu-svr" in methods:
        C = tune("nu-svr C", [1.0] if a.quick else [0.3, 1.0, 3.0], lambda c: lambda: Svr(c, a.jobs), tf)
        results.append(evaluate("nu-svr", f"RBF, nu=0.5, C={C:g}, per joint",
                                f"C tuned on fold {tf.k}", lambda: Svr(C, a.jobs), folds))
    if "gmr" in methods:
        K = tune("gmr K", [5, 10] if a.quick else [5, 10, 20, 40], lambda k: lambda: GlobalGmr(k), tf)
        results.append(evaluate("gmr", f"global, K={K}", f"gmr package; K tuned on fold {tf.k}",
                                lambda: GlobalGmr(K), folds))
    if "local-gmr" in methods:
        for cfg in a.local.split(","):
            N, M = (int(v) for v in cfg.split(":"))
            results.append(run_local(data, folds, N, M, a.out, a.reg_covar, a.tol))

    if "bindings" in methods:
        ilogmr = import_bindings()
        if ilogmr is None:
            log("bindings: the module ilogmr (src/python) is not installed: row skipped (tools/setup installs it)")
        else:
            N, M = (int(v) for v in a.local.split(",")[0].split(":"))
            results.append(run_bindings(ilogmr, folds, N, M, a.reg_covar, a.tol, a.em_max_iterations))

    doc = {"rows": len(data), "n_folds": a.n_folds, "folds": fold_ids,
           "fold_ranges": [list(f.range) for f in folds], "max_queries": a.max_queries,
           "tuning_fold": tf.k, "threads": os.environ["OMP_NUM_THREADS"],
           "seconds": time.time() - T0, "results": results}
    with open(os.path.join(a.out, "peers.json"), "w") as f:
        json.dump(doc, f, indent=1)
    with open(os.path.join(a.out, "peers.tsv"), "w") as f:
        f.write("#method\tparams\tnote\tms_single\tms_batch\tfit_s\t" +
                "\t".join(f"nmse{j + 1}" for j in range(N_OUTPUTS)) + "\n")
        for r in results:
            f.write("\t".join([r["method"], r["params"], r["note"].replace("\t", " "),
                               f"{r['ms_single']:.6g}", f"{r['ms_batch']:.6g}", f"{r['fit_s']:.6g}"]
                              + [f"{v:.8g}" for v in r["nmse"]]) + "\n")
    log(f"wrote {a.out}/peers.json and peers.tsv")


if __name__ == "__main__":
    main()
