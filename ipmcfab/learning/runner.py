"""Run one optimiser against a measured objective and score what it would recommend.

Every method is an ask/tell object with ``recommend()``. After each evaluation the runner
records the gait the method would deploy (BO: the observed gait with the best posterior mean;
PG: its current policy; random search: its best observation) and scores it on the noise-free
objective, never on the noisy reading that happened to be lucky.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import TargetRule
from ipmcfab.learning.bayesopt import BayesianOptimizer
from ipmcfab.learning.gp import MeanFunction
from ipmcfab.learning.kernels import Kernel
from ipmcfab.learning.model_prior import MODEL_PRIOR_RESIDUAL_VARIANCE, ModelSource, prior_means
from ipmcfab.learning.policy_gradient import PolicyGradient
from ipmcfab.learning.random_search import RandomSearch
from ipmcfab.learning.transfer import SimulationPrior, transfer_optimizer
from ipmcfab.progress import ProgressCallback, report

__all__ = [
    "METHODS",
    "AskTell",
    "RunResult",
    "make_optimizer",
    "MAX_EVALUATIONS",
    "check_evaluations",
    "run_optimization",
    "evaluations_to_reach",
]

FloatArray = NDArray[np.float64]
#: Batched evaluation: (n, d) inputs -> (n,) values.
BatchFunction = Callable[[FloatArray], FloatArray]

#: The optimiser methods, by name, everywhere (``optimize``, ``experiment``, ``campaign``,
#: ``build``): Bayesian optimisation (paper Alg. 1), with the dynamics model as its prior mean
#: (Alg. 2), with a GP trained in simulation as its prior (transfer, Fig. 9), policy gradient
#: (Kohl and Stone) and random search.
METHODS: tuple[str, ...] = ("bo", "bo-residual", "bo-transfer", "pg", "random")


class AskTell(Protocol):
    """What every caller needs of an optimiser (maximisation)."""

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
    bounds: Sequence[tuple[float, float]],
    periodic: Sequence[bool],
    seed: int,
    *,
    initial: FloatArray | None = None,
    target: float | TargetRule | None = None,
    model: MeanFunction | ModelSource | None = None,
    sim_prior: SimulationPrior | None = None,
    kernel: Kernel | None = None,
) -> AskTell:
    """Build a fresh optimiser: the one factory of every method.

    Only what the caller gives is passed on: with ``target`` and ``kernel`` left None the
    optimiser keeps its own defaults (acquisition, target rule, kernel).

    Args:
        method: one of :data:`METHODS`.
        bounds, periodic: the search space, (d,) of each.
        seed: the optimiser's seed.
        initial: (d,) starting policy of ``pg`` (default all zeros).
        target: the PI target (a value or a rule); None = the optimiser's default.
        model: the existing model for ``bo-residual``: a function ``f_e`` (inputs -> value),
            or a :class:`~ipmcfab.learning.model_prior.ModelSource`, whose prior is the robot's
            model with stiction, smoothed (:func:`~ipmcfab.learning.model_prior.prior_means`).
        sim_prior: the simulation GP for ``bo-transfer``.
        kernel: the GP kernel (e.g. time-aware); None = the default (for ``bo-transfer``,
            the kernel fitted in simulation).

    Raises:
        OptimizerError: an unknown method or a missing ingredient, naming the field.
    """
    chosen: dict[str, Any] = {}
    if target is not None:
        chosen["target"] = target
    if kernel is not None:
        chosen["kernel"] = kernel
    if method == "bo":
        return BayesianOptimizer(bounds, periodic, seed=seed, **chosen)
    if method == "bo-residual":
        if model is None:
            raise OptimizerError(
                "method bo-residual needs a model (the simulator) as its prior", field="method"
            )
        if isinstance(model, ModelSource):
            chosen["residual_variance"] = MODEL_PRIOR_RESIDUAL_VARIANCE
            return BayesianOptimizer(
                bounds, periodic, prior_mean=prior_means(model), seed=seed, **chosen
            )
        return BayesianOptimizer(bounds, periodic, prior_mean=model, seed=seed, **chosen)
    if method == "bo-transfer":
        if sim_prior is None:
            raise OptimizerError(
                "method bo-transfer needs a GP trained in simulation", field="method"
            )
        if kernel is None:
            return transfer_optimizer(sim_prior, seed=seed, **chosen)
        return BayesianOptimizer(
            sim_prior.space.bounds.tolist(),
            sim_prior.space.periodic.tolist(),
            prior_mean=sim_prior.mean,
            seed=seed,
            **chosen,
        )
    if method in ("pg", "random") and chosen:
        raise OptimizerError(
            f"method {method} has no target or kernel; they apply to the Bayesian methods",
            field="method",
        )
    if method == "pg":
        start = np.zeros(len(bounds)) if initial is None else initial
        return PolicyGradient(bounds, periodic, start, seed=seed)
    if method == "random":
        return RandomSearch(bounds, periodic, seed=seed)
    raise OptimizerError(
        f"method {method!r} is unknown: use one of {', '.join(METHODS)}", field="method"
    )


#: assumption: the most evaluations one run may ask for. Every Bayesian step refits a GP on all
#: previous points (O(n^3) per fit, several starts), so 1000 evaluations already take hours;
#: the paper's runs use tens (Fig. 6, Fig. 9).
MAX_EVALUATIONS = 1000


def check_evaluations(n_evaluations: int, field: str = "n_evaluations") -> int:
    """Return ``n_evaluations`` if it is within 1-:data:`MAX_EVALUATIONS`.

    Raises:
        OptimizerError: out of range, naming ``field``.
    """
    if not 1 <= n_evaluations <= MAX_EVALUATIONS:
        raise OptimizerError(
            f"{field} must be within 1-{MAX_EVALUATIONS} (each Bayesian step refits a GP on "
            f"every point so far), got {n_evaluations}",
            field=field,
        )
    return int(n_evaluations)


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
    check_evaluations(n_evaluations)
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
