"""Transfer: a GP trained on simulation results as the prior of optimising the plant.

The paper runs Bayesian optimisation on the dynamics model first and uses the GP trained there
as the prior for the real robot. :func:`fit_simulation_prior` fits that GP (in the optimiser's
unit cube, with the same default kernel); :func:`transfer_optimizer` builds the plant's
optimiser with the simulation GP's posterior mean as its prior mean and, optionally, the
simulation kernel's hyperparameters (as the starting point of the fit, or frozen).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import TargetRule
from ipmcfab.learning.bayesopt import BayesianOptimizer, default_kernel
from ipmcfab.learning.gp import GaussianProcess
from ipmcfab.learning.space import SearchSpace

__all__ = ["SimulationPrior", "fit_simulation_prior", "transfer_optimizer"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SimulationPrior:
    """A GP fitted to simulated evaluations, usable as a prior mean in input units."""

    space: SearchSpace
    gp: GaussianProcess

    def mean(self, X: FloatArray) -> FloatArray:
        """Posterior mean of the simulation GP at inputs ``X`` (n, d), (n,)."""
        mean, _ = self.gp.predict(self.space.to_unit(np.atleast_2d(X)), return_std=False)
        return mean


def fit_simulation_prior(
    X: FloatArray,
    y: FloatArray,
    bounds: Sequence[Sequence[float]],
    periodic: Sequence[bool] | None = None,
    seed: int = 0,
) -> SimulationPrior:
    """Fit a GP to simulated evaluations ``X`` (n, d) -> ``y`` (n,) (n >= 2)."""
    space = SearchSpace.make(bounds, periodic)
    X = space.check_points(np.atleast_2d(np.asarray(X, dtype=float)), "X")
    if len(X) < 2:
        raise OptimizerError("a simulation prior needs at least 2 simulated evaluations")
    gp = GaussianProcess(default_kernel(space.periodic), seed=seed).fit(space.to_unit(X), y)
    return SimulationPrior(space=space, gp=gp)


def transfer_optimizer(
    prior: SimulationPrior,
    target: float | TargetRule | None = None,
    seed: int = 0,
    hyperparameters: str = "start",
) -> BayesianOptimizer:
    """A Bayesian optimiser for the plant with the simulation GP as its prior.

    Args:
        prior: from :func:`fit_simulation_prior`.
        target: as for :class:`BayesianOptimizer`.
        seed: seed of the optimiser.
        hyperparameters: ``"start"`` (simulation kernel as the first start of every fit),
            ``"frozen"`` (keep it), or ``"none"`` (mean only, default kernel).
    """
    if hyperparameters not in ("start", "frozen", "none"):
        raise OptimizerError(
            f"unknown hyperparameters mode {hyperparameters!r}: use start, frozen or none"
        )
    kernel = None if hyperparameters == "none" else prior.gp.kernel_
    return BayesianOptimizer(
        prior.space.bounds.tolist(),
        prior.space.periodic.tolist(),
        target=target,
        prior_mean=prior.mean,
        seed=seed,
        kernel=kernel,
        fit_kernel=hyperparameters != "frozen",
    )
