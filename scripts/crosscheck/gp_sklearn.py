"""uq's Gaussian-process fit against scikit-learn's on the same runs.

    python3 scripts/crosscheck/gp_sklearn.py SURROGATE_JSON...

Each SURROGATE_JSON is a saved surrogate (`<folder>/summary/surrogate-<output>.json`): its runs
in uq's unit-cube coordinates, their outputs, and uq's fitted hyperparameters. scikit-learn's
GaussianProcessRegressor is fitted to the same runs with the same kernel family (Matérn 5/2 or
squared exponential with a length scale per input, a signal variance and a white-noise term,
outputs standardised), by maximum likelihood with 30 restarts. Printed: both fits' length scales,
signal and noise sd, and scikit-learn's log marginal likelihood at its own optimum and at uq's
hyperparameters. uq fits a constant (or linear) mean by generalised least squares and, when its
model choice says so, maximises the restricted likelihood, where scikit-learn takes the sample
mean and the plain likelihood: the two optima differ by that much and no more, so uq's point
should sit within about a log unit of scikit-learn's maximum.
Needs scikit-learn (pip install scikit-learn).
"""
import json
import sys
import warnings

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

# scikit-learn warns when a length scale reaches its bound (an input the output ignores)
warnings.filterwarnings("ignore", category=UserWarning)
warnings.filterwarnings("ignore", message=".*close to the specified")

for path in sys.argv[1:]:
    s = json.load(open(path))
    g = s["gp"]
    d = g["dim"]
    x = np.array(g["x"]).reshape(-1, d)
    y_raw = np.array(g["y"])
    ys = y_raw.std()
    base = Matern(length_scale=np.ones(d), length_scale_bounds=(1e-3, 1e3), nu=2.5) if g["kernel"] == "Matern52" else RBF(length_scale=np.ones(d), length_scale_bounds=(1e-3, 1e3))
    kernel = ConstantKernel(1.0, (1e-4, 1e4)) * base + WhiteKernel(0.1, (1e-8, 2.0))
    gpr = GaussianProcessRegressor(kernel=kernel, normalize_y=True, n_restarts_optimizer=30, random_state=0).fit(x, y_raw)
    k = gpr.kernel_
    sk_ls = k.k1.k2.length_scale
    sk_signal = np.sqrt(k.k1.k1.constant_value) * ys
    sk_noise = np.sqrt(k.k2.noise_level) * ys
    # uq's hyperparameters in scikit-learn's parametrisation (log of constant, length scales, noise)
    uq_theta = np.log(np.r_[(g["signal_sd"] / ys) ** 2, g["length_scales"], (g["noise_sd"] / ys) ** 2])
    lml_uq = gpr.log_marginal_likelihood(uq_theta)
    print(f"{path}: {len(y_raw)} runs, {d} inputs, {g['kernel']}, mean {g['mean']}, uq's likelihood {g['likelihood']}")
    print(f"  length scales  uq      {np.array2string(np.array(g['length_scales']), precision=3)}")
    print(f"                 sklearn {np.array2string(sk_ls, precision=3)}")
    print(f"  signal sd      uq {g['signal_sd']:.4g}  sklearn {sk_signal:.4g}")
    print(f"  noise sd       uq {g['noise_sd']:.4g}  sklearn {sk_noise:.4g}  ({100 * (g['noise_sd'] / sk_noise - 1):+.1f} %)")
    print(f"  sklearn's log marginal likelihood: at its optimum {gpr.log_marginal_likelihood_value_:.3f}, at uq's hyperparameters {lml_uq:.3f}")
