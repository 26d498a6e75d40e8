"""tools/py/gpr_ard.py, the SARCOS GPR peer's optimiser, against scikit-learn on small data:
the log marginal likelihood and its gradient equal scikit-learn's at random hyperparameters, and
the optimum reaches at least scikit-learn's own (L-BFGS-B from the same start) and predicts alike."""
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "py"))
import gpr_ard  # noqa: E402
import sarcos_peers  # noqa: E402
from sklearn.gaussian_process import GaussianProcessRegressor  # noqa: E402

rng = np.random.default_rng(3)
n, d = 150, 4
X = rng.normal(size=(n, d))
y = np.sin(1.5 * X[:, 0]) + 0.3 * X[:, 1] ** 2 + 0.05 * rng.normal(size=n)  # X[:, 2:] irrelevant
ref = GaussianProcessRegressor(sarcos_peers.gpr_kernel(d), optimizer=None).fit(X, y)

for trial in range(5):
    theta = rng.uniform(-2.0, 1.5, size=d + 2)
    theta[-1] = rng.uniform(-6.0, -1.0)
    want, want_grad = ref.log_marginal_likelihood(theta, eval_gradient=True)
    got, got_grad = gpr_ard.neg_lml(theta, X, y)
    assert abs(-got - want) <= 1e-8 * max(1.0, abs(want)), (trial, -got, want)
    assert np.allclose(-got_grad, want_grad, rtol=1e-6, atol=1e-8), (trial, -got_grad, want_grad)

theta0 = ref.kernel.theta
bounds = np.exp(ref.kernel.bounds)
theta, res = gpr_ard.optimise(X, y, theta0, bounds)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    sk = GaussianProcessRegressor(sarcos_peers.gpr_kernel(d), n_restarts_optimizer=0).fit(X, y)
ours = -gpr_ard.neg_lml(theta, X, y)[0]
assert ours >= sk.log_marginal_likelihood_value_ - 1e-3, (ours, sk.log_marginal_likelihood_value_)
# the irrelevant inputs get long length scales, the relevant ones short
scales = np.exp(theta[1:1 + d])
assert scales[:2].max() < scales[2:].min(), scales
Xq = rng.normal(size=(40, d))
mine = GaussianProcessRegressor(gpr_ard.kernel_of(theta, d), optimizer=None).fit(X, y).predict(Xq)
assert np.max(np.abs(mine - sk.predict(Xq))) < 0.05 * np.std(y), np.max(np.abs(mine - sk.predict(Xq)))
print(f"sarcos_gpr_test: ok (log ML {ours:.3f}, scikit-learn's optimum {sk.log_marginal_likelihood_value_:.3f})")
