"""Run one optimiser against a measured objective and score what it would recommend.

Every method is an ask/tell object with ``recommend()``. After each evaluation the runner
records the gait the method would deploy (BO: the observed gait with the best posterior mean;
PG: its current policy; random search: its best observation) and scores it on the noise-free
objective, never on the noisy reading that happened to be lucky.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import TargetRule
from ipmcfab.learning.bayesopt import BayesianOptimizer
from ipmcfab.learning.gp import MeanFunction
from ipmcfab.learning.objective import GaitObjective
from ipmcfab.learning.policy_gradient import PolicyGradient
from ipmcfab.learning.random_search import RandomSearch
from ipmcfab.learning.transfer import SimulationPrior, transfer_optimizer
from ipmcfab.progress import ProgressCallback, report

__all__ = [
    "METHODS",
    "AskTell",
    "RunResult",
    "make_optimizer",
    "run_optimization",
    "evaluations_to_reach",
]

FloatArray = NDArray[np.float64]
#: Batched evaluation: (n, d) inputs -> (n,) values.
BatchFunction = Callable[[FloatArray], FloatArray]

#: Method names accepted by :func:`make_optimizer`.
METHODS: tuple[str, ...] = ("bo", "bo-residual", "bo-transfer", "pg", "random")


class AskTell(Protocol):
    """What the runner needs of an optimiser."""

    def ask(self) -> FloatArray:
        """Next input (d,)."""
        ...

    def tell(self, x: FloatArray, y: float) -> None:
        """Record an observation."""
        ...

    def recommend(self) -> FloatArray:
        """The input the method would deploy now (d,)."""
        ...


@dataclass(frozen=True)
class RunResult:
    """One optimisation run.

    Attributes:
        evaluated: (n, d) inputs evaluated, in order.
        observed: (n,) their (noisy) measured values.
        recommended: (n, d) the recommendation after each evaluation.
        score: (n,) noise-free value of each recommendation.
        seconds: wall-clock time of the run (s).
    """

    evaluated: FloatArray
    observed: FloatArray
    recommended: FloatArray
    score: FloatArray
    seconds: float

    @property
    def best_recommendation(self) -> tuple[FloatArray, float]:
        """The final recommendation (d,) and its noise-free value."""
        return self.recommended[-1].copy(), float(self.score[-1])


def make_optimizer(
    method: str,
    objective: GaitObjective,
    seed: int,
    initial: FloatArray | None = None,
    target: float | TargetRule | None = None,
    model: MeanFunction | None = None,
    sim_prior: SimulationPrior | None = None,
) -> AskTell:
    """Build an optimiser for ``objective``'s free phases.

    Args:
        method: one of :data:`METHODS`.
        objective: gives the bounds and periodicity.
        seed: the optimiser's seed.
        initial: (d,) starting policy, required by ``pg``.
        target: PI target (None = best observed).
        model: the existing model ``f_e`` for ``bo-residual`` (free phases -> speed).
        sim_prior: the simulation GP for ``bo-transfer``.
    """
    bounds, periodic = objective.bounds, objective.periodic
    if method == "bo":
        return BayesianOptimizer(bounds, periodic, target=target, seed=seed)
    if method == "bo-residual":
        if model is None:
            raise OptimizerError("method bo-residual needs a model (the simulator) as its prior")
        return BayesianOptimizer(bounds, periodic, target=target, prior_mean=model, seed=seed)
    if method == "bo-transfer":
        if sim_prior is None:
            raise OptimizerError("method bo-transfer needs a GP trained in simulation")
        return transfer_optimizer(sim_prior, target=target, seed=seed)
    if method == "pg":
        start = np.zeros(objective.n_free) if initial is None else initial
        return PolicyGradient(bounds, periodic, start, seed=seed)
    if method == "random":
        return RandomSearch(bounds, periodic, seed=seed)
    raise OptimizerError(f"unknown method {method!r}: use one of {', '.join(METHODS)}")


def run_optimization(
    optimizer: AskTell,
    measure: BatchFunction,
    score: BatchFunction,
    n_evaluations: int,
    initial: FloatArray | None = None,
    progress: ProgressCallback | None = None,
    label: str = "",
) -> RunResult:
    """Evaluate ``n_evaluations`` inputs chosen by ``optimizer``.

    Args:
        optimizer: an ask/tell optimiser.
        measure: the (noisy) measurement, batched.
        score: the noise-free value used to score recommendations, batched.
        n_evaluations: number of trials (every evaluation counts).
        initial: (d,) first trial for methods that do not start from a policy (BO, random);
            a policy-gradient optimiser already starts there.
        progress: called after each evaluation.
        label: progress label.
    """
    if n_evaluations < 1:
        raise OptimizerError(f"the number of evaluations must be >= 1, got {n_evaluations}")
    start = time.perf_counter()
    X: list[FloatArray] = []
    y: list[float] = []
    recs: list[FloatArray] = []
    batch = optimizer.n_perturbations if isinstance(optimizer, PolicyGradient) else 1
    pending_initial = None if isinstance(optimizer, PolicyGradient) else initial
    while len(y) < n_evaluations:
        if pending_initial is not None:
            xs = np.atleast_2d(np.asarray(pending_initial, dtype=float))
            pending_initial = None
        else:
            xs = np.array([optimizer.ask() for _ in range(min(batch, n_evaluations - len(y)))])
        values = np.asarray(measure(xs), dtype=float).reshape(-1)
        for x, v in zip(xs, values, strict=True):
            optimizer.tell(x, float(v))
            X.append(x)
            y.append(float(v))
            recs.append(optimizer.recommend())
            report(progress, len(y), n_evaluations, label)
    R = np.array(recs)
    return RunResult(
        evaluated=np.array(X),
        observed=np.array(y),
        recommended=R,
        score=np.asarray(score(R), dtype=float).reshape(-1),
        seconds=time.perf_counter() - start,
    )


def evaluations_to_reach(score: FloatArray, level: float) -> int | None:
    """The first evaluation (1-based) whose recommendation scores >= ``level``; None if never."""
    hits = np.flatnonzero(np.asarray(score) >= level)
    return int(hits[0]) + 1 if hits.size else None
