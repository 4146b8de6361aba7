"""Bayesian optimisation with an ask/tell interface (paper Alg. 1; Alg. 2 via a prior mean).

>>> opt = BayesianOptimizer(bounds=[(0, 360)] * 3, periodic=[True] * 3, target=None, seed=0)
>>> x = opt.ask()            # (3,) next gait to try
>>> opt.tell(x, speed)       # maximisation
>>> x_best, y_best = opt.best

Each ``ask`` fits a :class:`~ipmcfab.learning.gp.GaussianProcess` to everything told so far (in
the unit cube of :mod:`ipmcfab.learning.space`), builds the acquisition of
:mod:`ipmcfab.learning.acquisition` with the target rule, and maximises it with
:func:`~ipmcfab.learning.acqopt.maximize_acquisition`. The three pieces stay separate.

Custom kernels (``kernel=``) see the unit-cube inputs: column ``i`` is ``(x_i - lo_i) / (hi_i -
lo_i)``, so periodic inputs have period 1. A kernel whose ``uses_trial_index`` is true also gets
the trial index as one more, last column: 0, 1, 2, ... for the observations in the order they
were told, and the index of the coming trial (the number of observations) for every candidate.
That is all a time-aware (forgetting) kernel needs, e.g. ``Product(SquaredExponential(...,
dims=range(d)), MyForgetting(dim=d))``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.stats import qmc

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acqopt import maximize_acquisition
from ipmcfab.learning.acquisition import (
    BestObserved,
    ExpectedImprovement,
    KnownTarget,
    ProbabilityOfImprovement,
    TargetRule,
    UpperConfidenceBound,
)
from ipmcfab.learning.gp import GaussianProcess, MeanFunction
from ipmcfab.learning.kernels import Kernel, SquaredExponential
from ipmcfab.learning.space import SearchSpace

__all__ = ["BayesianOptimizer", "default_kernel", "ACQUISITIONS"]

FloatArray = NDArray[np.float64]
AcquisitionName = Literal["pi", "ei", "ucb"]
ACQUISITIONS: tuple[str, ...] = ("pi", "ei", "ucb")


def default_kernel(periodic: ArrayLike) -> SquaredExponential:
    """The SE-ARD kernel for the unit cube: period 1 on periodic inputs.

    Initial length scale 0.2 (72 deg on a phase) and bounds 0.03-5 are assumptions: below 0.03
    (11 deg) the GP could explain noise by wiggles; above 5 an input is irrelevant.
    """
    per = [1.0 if p else None for p in np.asarray(periodic, dtype=bool).reshape(-1)]
    return SquaredExponential(
        [0.2] * len(per),
        1.0,
        periods=per,
        length_scale_bounds=(0.03, 5.0),
        signal_variance_bounds=(1e-2, 1e2),
    )


class _UnitModel:
    """A fitted GP seen from unit-cube candidates (appending the trial index if asked)."""

    def __init__(self, gp: GaussianProcess, next_index: int | None) -> None:
        self.gp = gp
        self.next_index = next_index

    def predict(self, U: FloatArray) -> tuple[FloatArray, FloatArray]:
        if self.next_index is not None:
            U = np.column_stack([U, np.full(len(U), float(self.next_index))])
        return self.gp.predict(U, return_std=True)


class BayesianOptimizer:
    """Ask/tell Bayesian optimiser (maximisation).

    Args:
        bounds: (d, 2) ``(lo, hi)`` per input, e.g. ``[(0, 360)] * 3`` for three phases (deg).
        periodic: (d,) whether each input wraps around (phases); default none.
        target: the target T of the PI acquisition: ``None`` = best observed, a float = a known
            reachable value (same units as y), or a rule ``T(y)`` such as
            :class:`~ipmcfab.learning.acquisition.ShrinkingTarget`. EI uses the best observed
            value unless a rule or value is given; UCB ignores it.
        prior_mean: ``m(X (n, d)) -> (n,)`` in input units; the GP models ``y - m`` (Alg. 2 when
            ``m`` is a dynamics model, transfer when ``m`` is a GP trained in simulation).
        seed: seeds the initial design, the hyperparameter starts and the acquisition search.
        acquisition: ``"pi"`` (paper Eq. 12), ``"ei"`` or ``"ucb"``.
        kernel: a unit-cube kernel (see the module docstring); default :func:`default_kernel`.
        fit_kernel: learn the kernel and noise hyperparameters at every ``ask`` (False keeps the
            given kernel, e.g. one transferred from simulation).
        n_initial: observations below which ``ask`` returns quasi-random (Sobol) points.
        noise_variance: initial noise variance of the normalised observations.
    """

    def __init__(
        self,
        bounds: Sequence[Sequence[float]],
        periodic: Sequence[bool] | None = None,
        target: float | TargetRule | None = None,
        prior_mean: MeanFunction | None = None,
        seed: int = 0,
        *,
        acquisition: str = "pi",
        kernel: Kernel | None = None,
        fit_kernel: bool = True,
        n_initial: int = 2,
        noise_variance: float = 1e-2,
    ) -> None:
        self.space = SearchSpace.make(bounds, periodic)
        if acquisition not in ACQUISITIONS:
            raise OptimizerError(
                f"unknown acquisition {acquisition!r}: use one of {', '.join(ACQUISITIONS)}"
            )
        self.acquisition = acquisition
        if target is None:
            self.target_rule: TargetRule = BestObserved()
        elif isinstance(target, int | float):
            self.target_rule = KnownTarget(float(target))
        elif callable(target):
            self.target_rule = target
        else:
            raise OptimizerError(f"target must be None, a number or a rule T(y), got {target!r}")
        if n_initial < 1:
            raise OptimizerError(f"n_initial must be >= 1, got {n_initial}")
        if kernel is not None and not isinstance(kernel, Kernel):
            raise OptimizerError("kernel must be an ipmcfab.learning.kernels.Kernel")
        self.prior_mean = prior_mean
        self.seed = int(seed)
        self.kernel = default_kernel(self.space.periodic) if kernel is None else kernel
        self.fit_kernel = fit_kernel
        self.n_initial = int(n_initial)
        self.noise_variance = float(noise_variance)
        self._rng = np.random.default_rng(self.seed)
        self._design = qmc.Sobol(self.space.dim, scramble=True, seed=self.seed).random(
            max(2, 1 << int(np.ceil(np.log2(max(2, self.n_initial)))))
        )
        self._X = np.zeros((0, self.space.dim))
        self._y = np.zeros(0)
        self._n_design_used = 0
        self._gp: GaussianProcess | None = None
        self._gp_n = -1

    # --- data -----------------------------------------------------------------------------
    @property
    def X(self) -> FloatArray:
        """(n, d) the observed inputs, in the order told (periodic ones wrapped)."""
        return self._X.copy()

    @property
    def y(self) -> FloatArray:
        """(n,) the observed values."""
        return self._y.copy()

    @property
    def n_observations(self) -> int:
        """Number of observations told so far."""
        return len(self._y)

    def tell(self, x: FloatArray | Sequence[float], y: float) -> None:
        """Record one observation: ``x`` (d,) and its value ``y`` (to be maximised)."""
        x_arr = np.asarray(x, dtype=float)
        if x_arr.ndim != 1:
            raise OptimizerError(f"tell: x must be one point (d,), got shape {x_arr.shape}")
        self.tell_many(x_arr[None, :], np.array([y], dtype=float))

    def tell_many(self, X: FloatArray, y: FloatArray | Sequence[float]) -> None:
        """Record many observations (seeding with existing data): ``X`` (n, d), ``y`` (n,)."""
        X_arr = self.space.check_points(np.atleast_2d(np.asarray(X, dtype=float)), "x")
        try:
            y_arr = np.asarray(y, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise OptimizerError(f"tell: y must be numbers: {exc}") from exc
        if y_arr.shape != (len(X_arr),):
            raise OptimizerError(f"tell: {len(X_arr)} points but {y_arr.size} values of y")
        if not np.all(np.isfinite(y_arr)):
            raise OptimizerError("tell: y is NaN or infinite; report a finite measurement")
        self._X = np.vstack([self._X, X_arr])
        self._y = np.concatenate([self._y, y_arr])

    @property
    def best(self) -> tuple[FloatArray, float]:
        """The best observation ``(x (d,), y)``."""
        if self.n_observations == 0:
            raise OptimizerError("best: no observations yet; tell() at least one")
        i = int(np.argmax(self._y))
        return self._X[i].copy(), float(self._y[i])

    # --- model ----------------------------------------------------------------------------
    def _unit_inputs(self, X: FloatArray) -> FloatArray:
        U = self.space.to_unit(X)
        if self.kernel.uses_trial_index:
            U = np.column_stack([U, np.arange(len(U), dtype=float)])
        return U

    def _unit_mean(self) -> MeanFunction | None:
        if self.prior_mean is None:
            return None
        mean, space = self.prior_mean, self.space

        def unit_mean(U: FloatArray) -> FloatArray:
            return np.asarray(mean(space.from_unit(U[:, : space.dim])), dtype=float)

        return unit_mean

    def model(self) -> GaussianProcess:
        """The GP fitted to all observations (in unit-cube inputs); refitted when data changed."""
        if self.n_observations == 0:
            raise OptimizerError("model: no observations yet; tell() at least one")
        if self._gp is None or self._gp_n != self.n_observations:
            start = self.kernel if self._gp is None else self._gp.kernel_
            noise = self.noise_variance if self._gp is None else self._gp.noise_variance_
            gp = GaussianProcess(
                start,
                mean=self._unit_mean(),
                noise_variance=noise,
                optimize=self.fit_kernel,
                seed=self.seed + self.n_observations,
            )
            self._gp = gp.fit(self._unit_inputs(self._X), self._y)
            self._gp_n = self.n_observations
        return self._gp

    def predict(self, X: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Posterior mean and std (each (n,)) at inputs ``X`` (n, d), for the next trial."""
        X = self.space.check_points(np.atleast_2d(np.asarray(X, dtype=float)), "X")
        index = self.n_observations if self.kernel.uses_trial_index else None
        return _UnitModel(self.model(), index).predict(self.space.to_unit(X))

    def recommend(self) -> FloatArray:
        """The observed input with the highest posterior mean (d,): robust to a lucky reading."""
        if self.n_observations < 2:
            return self.best[0]
        mean, _ = self.predict(self._X)
        return self._X[int(np.argmax(mean))].copy()

    # --- ask ------------------------------------------------------------------------------
    def ask(self) -> FloatArray:
        """The next input to evaluate (d,), in input units (periodic ones in [lo, hi))."""
        if self.n_observations < self.n_initial:
            i = self._n_design_used % len(self._design)
            self._n_design_used += 1
            return self.space.from_unit(self._design[i : i + 1])[0]
        gp = self.model()
        index = self.n_observations if self.kernel.uses_trial_index else None
        posterior = _UnitModel(gp, index)
        acquisition: Callable[[FloatArray], FloatArray]
        if self.acquisition == "pi":
            acquisition = ProbabilityOfImprovement(posterior, self.target_rule(self._y))
        elif self.acquisition == "ei":
            acquisition = ExpectedImprovement(posterior, self.target_rule(self._y))
        else:
            acquisition = UpperConfidenceBound(posterior)
        top = np.argsort(-self._y, kind="stable")[:3]
        unit_bounds = np.column_stack([np.zeros(self.space.dim), np.ones(self.space.dim)])
        found = maximize_acquisition(
            acquisition,
            unit_bounds,
            self.space.periodic,
            seed=self._rng,
            best_points=self.space.to_unit(self._X[top]),
        )
        return self.space.from_unit(found.x[None, :])[0]
