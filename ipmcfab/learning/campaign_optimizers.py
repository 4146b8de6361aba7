"""The optimiser behind each direction of a campaign, built from its settings.

One fresh, seeded optimiser per call, so that replaying the log (telling it every recorded
trial in order, then asking) reconstructs exactly what a live session would hold:

- ``bo``: :class:`~ipmcfab.learning.bayesopt.BayesianOptimizer` with PI; ``--prior model`` puts
  the dynamics model's speed in the GP's prior mean, which *is* the paper's Alg. 2 (see
  :mod:`ipmcfab.learning.residual`), so ``bo-residual`` is the same optimiser by name;
  ``--prior sim`` uses a GP fitted to simulated gaits as the prior (transfer, paper Fig. 9).
- ``pg``: finite-difference policy gradient, from a random policy (no prior) or from the best
  simulated gait (a prior).
- ``--time-aware`` multiplies the gait kernel by the forgetting kernel of
  :mod:`ipmcfab.learning.timeaware`.

The model's speed is signed along the robot's front (+x, "right"), so a leftward trial's prior
is the negated model speed: the same robot, the same gait, the other way.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from ipmcfab.errors import CampaignError
from ipmcfab.learning.bayesopt import BayesianOptimizer, default_kernel
from ipmcfab.learning.kernels import Kernel, SquaredExponential
from ipmcfab.learning.policy_gradient import PolicyGradient
from ipmcfab.learning.timeaware import time_aware_kernel
from ipmcfab.learning.transfer import SimulationPrior, fit_simulation_prior
from ipmcfab.measure.trials import CampaignConfig, Direction

__all__ = ["CampaignOptimizer", "make_optimizer", "model_speed_function", "N_SIM_GAITS"]

FloatArray = NDArray[np.float64]

#: assumption: 64 simulated gaits (a Sobol design) describe a 3-phase speed surface well enough
#: for a prior and cost well under a second with the fast simulator.
N_SIM_GAITS = 64


def model_speed_function(config: CampaignConfig, direction: Direction) -> Any:
    """``f(X (n, d)) -> (n,)`` model speed (cm/min) in ``direction`` of gaits ``X`` (phases of
    actuators 2..n, body 1 at 0), with the campaign's amplitude, frequency and trial length."""
    from ipmcfab.dynamics.chain import model_for_robot
    from ipmcfab.dynamics.fast import simulate_fast

    model = model_for_robot(config.robot)
    sign = 1.0 if direction == "right" else -1.0

    def speed(X: FloatArray) -> FloatArray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        phases = np.column_stack([np.zeros(len(X)), X])
        result = simulate_fast(
            model, phases, config.amplitude_v, config.frequency_hz, config.trial_s
        )
        return sign * np.asarray(result.speed_cm_min, dtype=float)

    return speed


def _simulated_design(
    config: CampaignConfig, direction: Direction
) -> tuple[FloatArray, FloatArray]:
    design = qmc.Sobol(config.n_inputs, scramble=True, seed=config.seed).random(N_SIM_GAITS)
    X = 360.0 * design
    return X, model_speed_function(config, direction)(X)


@functools.lru_cache(maxsize=8)
def _simulation_prior(settings_json: str, direction: Direction) -> SimulationPrior:
    """The simulation GP of a campaign (cached: it depends only on the settings)."""
    config = CampaignConfig.model_validate_json(settings_json)
    X, y = _simulated_design(config, direction)
    d = config.n_inputs
    return fit_simulation_prior(X, y, [(0.0, 360.0)] * d, [True] * d, seed=config.seed)


class CampaignOptimizer:
    """An ask/tell optimiser whose ``tell`` may be called for any recorded trial in order.

    Policy gradient (and Bayesian optimisation during its quasi-random initial design) hand
    out points from an internal sequence; a replayed ``tell`` first draws the point the live
    session drew, so the sequence stays where it was.
    """

    def __init__(self, inner: BayesianOptimizer | PolicyGradient) -> None:
        self.inner = inner

    def ask(self) -> FloatArray:
        """The next gait (d,) to try."""
        return np.asarray(self.inner.ask(), dtype=float)

    def tell(self, x: FloatArray, y: float) -> None:
        """Record a measured speed ``y`` (cm/min) at gait ``x`` (d,)."""
        inner = self.inner
        if isinstance(inner, PolicyGradient):
            inner.ask()
        elif inner.n_observations < inner.n_initial:
            inner.ask()
        inner.tell(x, y)

    @property
    def best(self) -> tuple[FloatArray, float]:
        """Best observation ``(x, y)``."""
        return self.inner.best


def make_optimizer(config: CampaignConfig, direction: Direction) -> CampaignOptimizer:
    """A fresh optimiser for one direction of the campaign described by ``config``.

    Raises:
        CampaignError: settings that contradict each other.
    """
    d = config.n_inputs
    bounds = [(0.0, 360.0)] * d
    periodic = [True] * d
    seed = config.seed * 2 + (0 if direction == "right" else 1)
    prior = "model" if config.method == "bo-residual" else config.prior
    if config.method == "bo-residual" and config.prior == "sim":
        raise CampaignError(
            "--method bo-residual uses the dynamics model as its prior; drop --prior sim"
        )
    if config.method == "pg":
        if config.time_aware:
            raise CampaignError("--time-aware needs a Gaussian-process method (bo, bo-residual)")
        if prior == "none":
            initial = np.random.default_rng(seed).uniform(0.0, 360.0, d)
        else:
            X, y = _simulated_design(config, direction)
            initial = X[int(np.argmax(y))]
        return CampaignOptimizer(PolicyGradient(bounds, periodic, initial, seed=seed))
    gait_kernel: SquaredExponential = default_kernel(periodic)
    prior_mean = None
    if prior == "model":
        prior_mean = model_speed_function(config, direction)
    elif prior == "sim":
        simulation = _simulation_prior(config.model_dump_json(), direction)
        prior_mean = simulation.mean
        fitted = simulation.gp.kernel_
        if isinstance(fitted, SquaredExponential):
            gait_kernel = fitted
    kernel: Kernel = gait_kernel
    if config.time_aware:
        kernel = time_aware_kernel(gait_kernel, config.epsilon)
    optimizer = BayesianOptimizer(
        bounds,
        periodic,
        target=config.target_cm_min,
        prior_mean=prior_mean,
        seed=seed,
        kernel=kernel,
    )
    return CampaignOptimizer(optimizer)
