"""Alg. 2 equals a GP with the model as its prior mean (Eq. 9 with m = f_e)."""

from __future__ import annotations

import numpy as np

from ipmcfab.learning.gp import GaussianProcess
from ipmcfab.learning.kernels import SquaredExponential
from ipmcfab.learning.residual import residual_optimizer


def _model(X: np.ndarray) -> np.ndarray:
    return np.sin(X[:, 0]) + 0.3 * X[:, 1]


def test_gp_on_the_error_plus_model_equals_gp_with_model_as_prior_mean() -> None:
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 3, (12, 2))
    f = _model(X) + 0.4 * np.cos(2 * X[:, 1])  # the plant differs from the model
    kernel = SquaredExponential([0.7, 0.9], 0.5)
    error_gp = GaussianProcess(kernel, noise_variance=1e-3, optimize=False, normalize_y=False)
    error_gp.fit(X, f - _model(X))  # Alg. 2: train on e = f - f_e
    prior_gp = GaussianProcess(
        kernel, mean=_model, noise_variance=1e-3, optimize=False, normalize_y=False
    ).fit(X, f)
    Xs = rng.uniform(0, 3, (7, 2))
    e_mean, e_std = error_gp.predict(Xs)
    mean, std = prior_gp.predict(Xs)
    np.testing.assert_allclose(mean, _model(Xs) + e_mean, rtol=1e-12)  # f_hat = f_e + e_hat
    np.testing.assert_allclose(std, e_std, rtol=1e-12)


def test_residual_optimizer_with_an_exact_model_proposes_the_model_optimum() -> None:
    # T just below the model's best value: only the model's optimum can reach it.
    opt = residual_optimizer(lambda X: -((X[:, 0] - 0.3) ** 2), [(0.0, 1.0)], target=-1e-3, seed=0)
    opt.tell_many(np.array([[0.9], [0.1]]), -((np.array([0.9, 0.1]) - 0.3) ** 2))
    mean, _ = opt.predict(np.array([[0.3], [0.6]]))
    np.testing.assert_allclose(mean, [0.0, -0.09], atol=1e-3)  # model + predicted error
    x = opt.ask()
    assert abs(x[0] - 0.3) < 0.05
