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
    LogExpectedImprovement,
    ProbabilityOfImprovement,
    TargetRule,
    UpperConfidenceBound,
)
from ipmcfab.learning.gp import GaussianProcess, MeanFunction
from ipmcfab.learning.kernels import (
    AdditiveKernel,
    HarmonicKernel,
    Kernel,
    LogNormalPrior,
    SquaredExponential,
    Sum,
)
from ipmcfab.learning.space import SearchSpace

__all__ = [
    "BayesianOptimizer",
    "default_kernel",
    "length_scale_prior",
    "ACQUISITIONS",
    "DEFAULT_ACQUISITION",
    "PRIOR_SCALES",
    "NOISE_PRIOR",
    "MEAN_SCALE_PRIOR",
    "RESIDUAL_VARIANCE",
]

FloatArray = NDArray[np.float64]
AcquisitionName = Literal["logei", "ei", "pi", "ucb"]
ACQUISITIONS: tuple[str, ...] = ("logei", "ei", "pi", "ucb")
#: The default acquisition: log expected improvement over the best observation (measured
#: best in benchmarks/learning.py; the paper's PI with T = best observed is ``"pi"``).
DEFAULT_ACQUISITION = "logei"
#: How a prior mean m(x) enters: ``"learned"`` = a m(x) + b with a > 0 and b learned with
#: the GP (survives a model that is off by a factor); ``"fixed"`` = m(x) itself (paper Alg. 2).
PRIOR_SCALES: tuple[str, ...] = ("learned", "fixed")
#: Prior on the noise variance of the standardised observations (BoTorch's default, LogNormal
#: with loc -4 and scale 1: a noise standard deviation around 14 % of the data's spread, and
#: wide). assumption: taken from BoTorch, checked in benchmarks/learning.py.
NOISE_PRIOR = LogNormalPrior(-4.0, 1.0)
#: Prior on the learned scale a of a prior mean a m(x) + b, in units where the model's and the
#: data's root-mean-square sizes are 1 (so a model off by a constant factor has a = 1 there):
#: log a ~ N(0, 1.5^2), i.e. a shape-preserving mismatch of 4.5x either way is one standard
#: deviation (assumption, measured in benchmarks/learning.py, part plant).
MEAN_SCALE_PRIOR = LogNormalPrior(0.0, 1.5)
#: Sobol points before the GP takes over, without a prior mean: 2 measured as good as d + 1 on
#: LBBL and better on LBLBL (benchmarks/learning.py); the priors keep a 2-point fit sane.
DEFAULT_N_INITIAL = 2
# From this many observations on, the likelihood is sharp enough that the previous fit (or the
# priors' medians) is the only start (assumption: checked in benchmarks/learning.py, where it
# keeps ask() at 100 observations under 0.1 s).
_MANY_OBSERVATIONS = 30
#: With a prior mean, the variance (in units of the data's scale) that the GP's kernel terms
#: start from, and the trigonometric mean's prior centres on: the model is taken to explain
#: about 90 % of the variation until the data say otherwise (assumption, measured in
#: benchmarks/learning.py, part plant).
RESIDUAL_VARIANCE = 0.1
# Sobol points over which a prior mean is standardised (its mean and spread over the box).
_N_REFERENCE = 64


def length_scale_prior(n_inputs: int, periodic: bool) -> LogNormalPrior:
    """The log-normal length-scale prior of the default kernel (unit-cube inputs).

    Non-periodic inputs: BoTorch's dimension-scaled prior, ``log l ~ N(sqrt 2 + log(d) / 2,
    3)`` (Hvarfner, Hellsten and Nardi 2024, "Vanilla Bayesian optimization performs great in
    high dimensions"): the typical distance between points grows like sqrt(d), and so does the
    length scale. Periodic inputs enter the kernel through the chord ``sin(pi u) / pi`` (at most
    1 / pi, a quarter of the unit interval's largest distance on average), so their location is
    lowered by log 4. assumption: the shift, checked against the unshifted prior in
    benchmarks/learning.py.
    """
    loc = float(np.sqrt(2.0) + 0.5 * np.log(max(1, n_inputs)))
    if periodic:
        loc -= float(np.log(4.0))
    return LogNormalPrior(loc, float(np.sqrt(3.0)))


def default_kernel(periodic: ArrayLike) -> SquaredExponential:
    """The SE-ARD kernel for the unit cube: period 1 on periodic inputs, MAP length scales.

    Length scales start at the prior's median and carry :func:`length_scale_prior`; the
    bounds 0.01-100 only keep the linear algebra sane. Signal variance 1 (the data are
    standardised), bounds 0.01-100.
    """
    flags = np.asarray(periodic, dtype=bool).reshape(-1)
    priors = [length_scale_prior(len(flags), bool(p)) for p in flags]
    return SquaredExponential(
        [float(np.exp(p.loc)) for p in priors],
        1.0,
        periods=[1.0 if p else None for p in flags],
        length_scale_bounds=(0.01, 100.0),
        signal_variance_bounds=(1e-2, 1e2),
        length_scale_prior=priors,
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


class _UnitPrior:
    """A prior mean in input units seen from unit-cube rows (remembering its last two calls,
    so that the training rows' values are reused while the likelihood is maximised)."""

    def __init__(self, mean: MeanFunction, space: SearchSpace) -> None:
        self.mean = mean
        self.space = space
        self._memo: list[FloatArray] = []
        values = self(qmc.Sobol(space.dim, scramble=True, seed=0).random(_N_REFERENCE))
        spread = float(values.std())
        #: (mean, spread) of the prior mean over the box, which standardises it.
        self.reference = (float(values.mean()), spread if spread > 0 else 1.0)

    def __call__(self, U: FloatArray) -> FloatArray:
        memo = self._memo
        for i in range(0, len(memo), 2):
            if memo[i] is U:
                return memo[i + 1]
        m = np.asarray(self.mean(self.space.from_unit(U[:, : self.space.dim])), dtype=float)
        m = m.reshape(-1)
        if m.shape != (len(U),) or not np.all(np.isfinite(m)):
            raise OptimizerError("the prior mean function must return (n,) finite values")
        memo[:] = [*memo[-2:], U, m]
        return m


class BayesianOptimizer:
    """Ask/tell Bayesian optimiser (maximisation).

    The defaults are the configuration measured best in ``benchmarks/learning.py`` (see
    docs/learning.md): log expected improvement over the best observation; a GP whose kernel is
    the SE-ARD kernel with log-normal length-scale priors (MAP), plus, when some inputs are
    periodic, a trigonometric mean (:class:`~ipmcfab.learning.kernels.HarmonicKernel`: first
    harmonics of the periodic inputs and of their differences, coefficients inferred); a Sobol
    start of 2 points; and, with a prior mean ``m``, the prior ``a m + b`` with
    ``a > 0`` and ``b`` learned with the GP's hyperparameters, starting from the model's own
    optimum. The paper's baselines are named options: ``target=BestObserved()`` (PI with T =
    best observed, Eq. 12), ``target=value`` (PI with a known reachable target),
    ``target=ShrinkingTarget()``, and ``prior_scale="fixed"`` (Alg. 2 as published).

    Args:
        bounds: (d, 2) ``(lo, hi)`` per input, e.g. ``[(0, 360)] * 3`` for three phases (deg).
        periodic: (d,) whether each input wraps around (phases); default none.
        target: the target T of the paper's PI (Eq. 12, same units as y): a float = a known
            reachable value, or a rule ``T(y)`` such as
            :class:`~ipmcfab.learning.acquisition.BestObserved` (the paper's baseline) or
            :class:`~ipmcfab.learning.acquisition.ShrinkingTarget`. Giving one selects PI unless
            ``acquisition`` says otherwise; for EI and log-EI it is the incumbent to improve
            on; UCB ignores it. ``None``: the best observed value (the default's incumbent).
        prior_mean: ``m(X (n, d)) -> (n,)`` in input units: a dynamics model (Alg. 2) or a GP
            trained in simulation (transfer); see ``prior_scale``. A sequence of them is a
            family of candidate models: every fit uses each in turn and keeps the GP with the
            highest log posterior (MAP model selection); the first is the one to start from.
        seed: seeds the initial design, the hyperparameter starts and the acquisition search.
        acquisition: ``"logei"``, ``"ei"``, ``"pi"`` (paper Eq. 12) or ``"ucb"``; default
            ``"logei"``, or ``"pi"`` when a target is given.
        kernel: the stationary unit-cube kernel (see the module docstring); default
            :func:`default_kernel`. The trigonometric mean and the scaled model are added to it.
        fit_kernel: learn the hyperparameters at every ``ask`` (False keeps the given ones,
            e.g. a kernel transferred from simulation).
        n_initial: observations below which ``ask`` returns quasi-random (Sobol) points;
            default 2 (the GP takes over from the third), or 0 with a prior mean (the model
            says where to start).
        noise_variance: initial noise variance of the normalised observations.
        harmonic: add the trigonometric mean on the periodic inputs; default: when there are
            periodic inputs.
        additive: add an additive kernel (a sum of one-input SE terms, one shared length
            scale; :class:`~ipmcfab.learning.kernels.AdditiveKernel`) on the non-periodic
            inputs; default: when there are two or more.
        prior_scale: ``"learned"`` (default: the GP's prior mean is ``a m(x) + b``, with
            ``a`` and ``b`` Gaussian and inferred with the GP) or ``"fixed"`` (the GP models
            ``y - m``, the paper's Alg. 2).
        residual_variance: with a prior mean, the variance (in units of the data's scale)
            the kernel terms start from and the trigonometric mean's prior centres on: how
            much of the variation the model is taken to leave unexplained (default
            :data:`RESIDUAL_VARIANCE`).
    """

    def __init__(
        self,
        bounds: Sequence[Sequence[float]],
        periodic: Sequence[bool] | None = None,
        target: float | TargetRule | None = None,
        prior_mean: MeanFunction | Sequence[MeanFunction] | None = None,
        seed: int = 0,
        *,
        acquisition: str | None = None,
        kernel: Kernel | None = None,
        fit_kernel: bool = True,
        n_initial: int | None = None,
        noise_variance: float = 1e-2,
        harmonic: bool | None = None,
        additive: bool | None = None,
        prior_scale: str = "learned",
        residual_variance: float = RESIDUAL_VARIANCE,
    ) -> None:
        self.space = SearchSpace.make(bounds, periodic)
        if acquisition is None:
            # A target is the paper's T of Eq. 12: given one, the paper's PI uses it.
            acquisition = DEFAULT_ACQUISITION if target is None else "pi"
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
        if prior_scale not in PRIOR_SCALES:
            raise OptimizerError(
                f"unknown prior_scale {prior_scale!r}: use one of {', '.join(PRIOR_SCALES)}"
            )
        if n_initial is None:
            n_initial = 0 if prior_mean is not None else DEFAULT_N_INITIAL
        if n_initial < 0 or (n_initial == 0 and prior_mean is None):
            raise OptimizerError(
                f"n_initial must be >= 1 (>= 0 with a prior mean), got {n_initial}"
            )
        if kernel is not None and not isinstance(kernel, Kernel):
            raise OptimizerError("kernel must be an ipmcfab.learning.kernels.Kernel")
        if not (np.isfinite(residual_variance) and residual_variance > 0):
            raise OptimizerError(f"residual_variance must be > 0, got {residual_variance}")
        self.residual_variance = float(residual_variance)
        if not (np.isfinite(noise_variance) and noise_variance > 0):
            raise OptimizerError(f"noise_variance must be > 0, got {noise_variance}")
        self.prior_mean = prior_mean
        self.prior_scale = prior_scale
        self.seed = int(seed)
        self.kernel = default_kernel(self.space.periodic) if kernel is None else kernel
        if kernel is None and prior_mean is not None:
            # The model explains most of the variation: its error starts small.
            self.kernel = self.kernel.with_theta(
                np.append(self.kernel.theta[:-1], np.log(self.residual_variance))
            )
        self.harmonic = bool(self.space.periodic.any()) if harmonic is None else bool(harmonic)
        n_plain = int((~self.space.periodic).sum())
        self.additive = n_plain >= 2 if additive is None else bool(additive)
        if self.additive and n_plain == 0:
            raise OptimizerError("additive=True needs at least one non-periodic input")
        if self.harmonic and not self.space.periodic.any():
            raise OptimizerError("harmonic=True needs at least one periodic input")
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
        means = (
            []
            if prior_mean is None
            else (list(prior_mean) if isinstance(prior_mean, Sequence) else [prior_mean])
        )
        if prior_mean is not None and not means:
            raise OptimizerError("prior_mean: an empty family of models")
        self._priors = [_UnitPrior(m, self.space) for m in means]
        #: The candidate model the last fit chose (index into the family).
        self.chosen_prior = 0
        self._prior = self._priors[0] if self._priors else None
        self.full_kernel = self._compose_kernel()

    def _compose_kernel(self) -> Kernel:
        """The GP's covariance: the stationary kernel plus the mean terms whose coefficients
        the GP infers (a Gaussian prior on linear coefficients is a finite-rank kernel)."""
        full = self.kernel
        if self.harmonic:
            dims = np.flatnonzero(self.space.periodic).tolist()
            v = 1.0 if self._prior is None else self.residual_variance
            prior = LogNormalPrior(float(np.log(v)), 1.5)
            full = Sum(full, HarmonicKernel(dims, v, variance_prior=prior))
        if self.additive:
            plain = np.flatnonzero(~self.space.periodic).tolist()
            v = 1.0 if self._prior is None else self.residual_variance
            full = Sum(
                full,
                AdditiveKernel(
                    plain,
                    v,
                    0.25,
                    variance_prior=LogNormalPrior(float(np.log(v)), 1.5),
                    length_scale_prior=LogNormalPrior(float(np.log(0.25)), 1.0),
                ),
            )
        return full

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
        if self.full_kernel.uses_trial_index:
            U = np.column_stack([U, np.arange(len(U), dtype=float)])
        return U

    def _next_index(self) -> int | None:
        return self.n_observations if self.full_kernel.uses_trial_index else None

    def model(self) -> GaussianProcess:
        """The GP fitted to all observations (in unit-cube inputs); refitted when data changed."""
        if self.n_observations == 0:
            raise OptimizerError("model: no observations yet; tell() at least one")
        if self._gp is None or self._gp_n != self.n_observations:
            start = self.full_kernel if self._gp is None else self._gp.kernel_
            noise = self.noise_variance if self._gp is None else self._gp.noise_variance_
            fits = []
            candidates: list[_UnitPrior | None] = list(self._priors) or [None]
            for prior in candidates:
                gp = GaussianProcess(
                    start,
                    mean=prior,
                    noise_variance=noise,
                    optimize=self.fit_kernel,
                    n_restarts=3 if self.n_observations < _MANY_OBSERVATIONS else 0,
                    seed=self.seed + self.n_observations,
                    noise_variance_prior=NOISE_PRIOR,
                    mean_scale_prior=MEAN_SCALE_PRIOR if self.prior_scale == "learned" else None,
                    mean_reference=None if prior is None else prior.reference,
                )
                fits.append(gp.fit(self._unit_inputs(self._X), self._y))
            # Model selection: the first of the best (the family's first on a tie).
            self.chosen_prior = int(np.argmax([gp.log_posterior_value_ for gp in fits]))
            self._gp = fits[self.chosen_prior]
            self._gp_n = self.n_observations
        return self._gp

    def predict(self, X: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Posterior mean and std (each (n,)) at inputs ``X`` (n, d), for the next trial."""
        X = self.space.check_points(np.atleast_2d(np.asarray(X, dtype=float)), "X")
        return _UnitModel(self.model(), self._next_index()).predict(self.space.to_unit(X))

    def recommend(self) -> FloatArray:
        """The observed input with the highest posterior mean (d,): robust to a lucky reading."""
        if self.n_observations < 2:
            return self.best[0]
        mean, _ = self.predict(self._X)
        return self._X[int(np.argmax(mean))].copy()

    # --- ask ------------------------------------------------------------------------------
    def _acquisition(self) -> Callable[[FloatArray], FloatArray]:
        posterior = _UnitModel(self.model(), self._next_index())
        if self.acquisition == "pi":
            return ProbabilityOfImprovement(posterior, self.target_rule(self._y))
        if self.acquisition == "ei":
            return ExpectedImprovement(posterior, self.target_rule(self._y))
        if self.acquisition == "logei":
            return LogExpectedImprovement(posterior, self.target_rule(self._y))
        return UpperConfidenceBound(posterior)

    def ask(self) -> FloatArray:
        """The next input to evaluate (d,), in input units (periodic ones in [lo, hi)).

        Below ``n_initial`` observations: the next point of a scrambled Sobol design. With a
        prior mean and no observation yet: the prior mean's maximiser. Otherwise the maximiser
        of the acquisition over the box, respecting periodic inputs.
        """
        unit_bounds = np.column_stack([np.zeros(self.space.dim), np.ones(self.space.dim)])
        if self.n_observations < self.n_initial or (
            self.n_observations == 0 and self._prior is None
        ):
            i = self._n_design_used % len(self._design)
            self._n_design_used += 1
            return self.space.from_unit(self._design[i : i + 1])[0]
        if self.n_observations == 0 and self._prior is not None:
            prior = self._prior
            found = maximize_acquisition(
                lambda U: prior(U), unit_bounds, self.space.periodic, seed=self._rng
            )
            return self.space.from_unit(found.x[None, :])[0]
        acquisition = self._acquisition()
        top = np.argsort(-self._y, kind="stable")[:3]
        found = maximize_acquisition(
            acquisition,
            unit_bounds,
            self.space.periodic,
            seed=self._rng,
            best_points=self.space.to_unit(self._X[top]),
        )
        return self.space.from_unit(found.x[None, :])[0]
