"""Exact GPR with an ARD RBF + white-noise kernel, hyperparameters by maximum marginal likelihood,
for the SARCOS peer on whole training folds (about 4,000 rows).

scikit-learn's optimiser forms the kernel's gradient as an n x n x (dims + 2) tensor (2.9 GB and
~20 s per evaluation at 4,000 rows, 21 inputs); here one evaluation is a Cholesky factor, the inverse
from it (LAPACK dpotri) and, per length scale, a product with the data, so a whole-fold optimisation
takes minutes. The kernel is scikit-learn's `gpr_kernel` of sarcos_peers.py:

    k(x, x') = c exp(-1/2 sum_d (x_d - x'_d)^2 / l_d^2) + s delta(x, x'),

optimised in log c, log l_d, log s within the same bounds (L-BFGS-B), the prediction made by
scikit-learn's GaussianProcessRegressor with the optimised kernel held fixed. A test
(tests/sarcos_gpr_test.py) checks the log marginal likelihood and its gradient against
scikit-learn's on a small set.
"""
import numpy as np
from scipy.linalg import cho_factor, cho_solve, lapack
from scipy.optimize import minimize
from scipy.spatial.distance import cdist

JITTER = 1e-10  # scikit-learn's default alpha, added to the diagonal as it does


def neg_lml(theta, X, y):
    """(-log marginal likelihood, its gradient) at theta = [log c, log l_1..l_d, log s]."""
    n, d = X.shape
    c, scales, s = np.exp(theta[0]), np.exp(theta[1:1 + d]), np.exp(theta[-1])
    Xs = X / scales
    cE = c * np.exp(-0.5 * cdist(Xs, Xs, "sqeuclidean"))
    K = cE.copy()
    K[np.diag_indices(n)] += s + JITTER
    try:
        L = cho_factor(K, lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        return np.inf, np.zeros_like(theta)
    alpha = cho_solve(L, y, check_finite=False)
    lml = -0.5 * y @ alpha - np.log(np.diag(L[0])).sum() - 0.5 * n * np.log(2 * np.pi)
    Kinv, info = lapack.dpotri(L[0], lower=1)
    if info != 0:
        return np.inf, np.zeros_like(theta)
    Kinv = np.tril(Kinv) + np.tril(Kinv, -1).T
    W = np.outer(alpha, alpha) - Kinv  # d lml / d theta = 1/2 tr(W dK/dtheta)
    M = W * cE
    grad = np.empty_like(theta)
    grad[0] = 0.5 * M.sum()
    # dK/dlog l_d = cE * (x_d - x'_d)^2 / l_d^2; sum_ij M_ij (x_id - x_jd)^2 = 2 (x_d^2 . M1 - x_d . M x_d)
    rows = M.sum(axis=1)
    grad[1:1 + d] = 0.5 * 2.0 * ((Xs ** 2).T @ rows - np.einsum("id,id->d", Xs, M @ Xs))
    grad[-1] = 0.5 * s * np.trace(W)
    return -lml, -grad


def optimise(X, y, theta0, bounds, max_iter=200):
    """theta (log hyperparameters) maximising the marginal likelihood from theta0, and the result."""
    r = minimize(neg_lml, theta0, args=(X, y), jac=True, method="L-BFGS-B",
                 bounds=np.log(np.asarray(bounds)), options={"maxiter": max_iter})
    return r.x, r


def kernel_of(theta, dim):
    """scikit-learn's ConstantKernel * RBF(ARD) + WhiteKernel at theta, bounds fixed."""
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
    return (ConstantKernel(np.exp(theta[0]), "fixed") * RBF(np.exp(theta[1:1 + dim]), "fixed")
            + WhiteKernel(np.exp(theta[-1]), "fixed"))
