"""Transfer: the simulation GP's posterior mean becomes the plant optimiser's prior mean."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.transfer import fit_simulation_prior, transfer_optimizer


def _sim(X: np.ndarray) -> np.ndarray:
    return np.cos(np.radians(X[:, 0] - 120.0))


def test_prior_mean_reproduces_the_simulation_and_guides_the_first_ask() -> None:
    X = np.linspace(0, 360, 24, endpoint=False)[:, None]
    prior = fit_simulation_prior(X, _sim(X), [(0.0, 360.0)], [True], seed=0)
    grid = np.linspace(0, 359, 50)[:, None]
    np.testing.assert_allclose(prior.mean(grid), _sim(grid), atol=0.02)
    opt = transfer_optimizer(prior, target=0.95, seed=0, hyperparameters="frozen")
    assert opt.fit_kernel is False
    opt.tell_many(np.array([[0.0], [300.0]]), _sim(np.array([[0.0], [300.0]])))
    x = opt.ask()
    assert abs(((x[0] - 120.0) + 180) % 360 - 180) < 20  # where the simulation says the peak is


def test_bad_transfer_arguments() -> None:
    with pytest.raises(OptimizerError, match="at least 2"):
        fit_simulation_prior(np.array([[1.0]]), np.array([1.0]), [(0.0, 360.0)], [True])
    X = np.array([[0.0], [90.0], [180.0]])
    prior = fit_simulation_prior(X, _sim(X), [(0.0, 360.0)], [True])
    with pytest.raises(OptimizerError, match="hyperparameters mode"):
        transfer_optimizer(prior, hyperparameters="copy")
