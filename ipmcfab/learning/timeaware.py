"""Degradation-aware optimisation: a kernel that forgets old trials smoothly.

IPMC actuators lose performance as they pass charge (paper "Experiment results and
discussion": the real robot's speeds fell with successive evaluations, which breaks the GP's
assumption that repeated trials of one gait come from one distribution). Time-varying Bayesian
optimisation (Bogunovic, Scarlett and Cevher 2016, "Time-varying Gaussian process bandit
optimization", AISTATS) models the objective as a GP whose value drifts from trial to trial:
the covariance of two observations is the gait kernel times

    k_time(i, j) = (1 - eps) ** (|i - j| / 2),

so a measurement taken ``|i - j|`` trials ago counts as if it came from a function that has
since moved by a fraction set by ``eps`` (eps = 0 is stationary BO; eps = 1 forgets at once).
This is the exponential (Ornstein-Uhlenbeck) kernel on the trial index, positive definite for
any ``eps`` in [0, 1). Here ``eps`` is learned with the other hyperparameters by maximising the
marginal likelihood, or set.

The trial index comes from :class:`~ipmcfab.learning.bayesopt.BayesianOptimizer`, which appends
it as the last input column for a kernel with ``uses_trial_index`` and puts the next trial's
index in that column for candidates.

Tracking is not planning. The paper's open challenge (Discussion) is control that plans for
degradation, e.g. projecting performance over time "based on general trends for similar IPMCs
and real-time degradation data". :class:`WearPrior` is such a trend (the wear law of similar
actuators) and :meth:`WearPrior.lifetime_fraction` what it projects: the mean health, relative
to now, over the trials left if a setting were kept. A learner that scores each trial by
``speed x lifetime_fraction(wear of its amplitude)`` values distance over the actuators'
lifetime, so the drive amplitude trades speed now against wear later.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.plant import STICTION_REFERENCE_V, PlantOptions, wear_factor
from ipmcfab.errors import OptimizerError
from ipmcfab.learning.kernels import Kernel, Product, SquaredExponential

__all__ = ["ForgettingKernel", "time_aware_kernel", "EPSILON_BOUNDS", "WearPrior"]

FloatArray = NDArray[np.float64]

#: assumption: eps below 1e-4 is stationary within any campaign of a few hundred trials, and
#: above 0.5 a trial two steps back keeps less than half its weight, which no real robot needs.
EPSILON_BOUNDS = (1e-4, 0.5)


def _rate(epsilon: float) -> float:
    """(1 - eps)^(d/2) = exp(-rate d) with rate = -log(1 - eps) / 2."""
    return float(-0.5 * np.log1p(-epsilon))


class ForgettingKernel(Kernel):
    """``(1 - eps) ** (|i - j| / 2)`` on the trial-index column (the last input column).

    Args:
        epsilon: forgetting rate per trial, 0 < eps < 1.
        learn: if true, eps is a hyperparameter (theta = log of the decay rate) learned within
            ``bounds``; if false it stays fixed and the kernel has no hyperparameters.
        bounds: (lo, hi) of eps when learned.
    """

    uses_trial_index = True

    def __init__(
        self,
        epsilon: float = 0.03,
        learn: bool = True,
        bounds: tuple[float, float] = EPSILON_BOUNDS,
    ) -> None:
        if not (np.isfinite(epsilon) and 0.0 < epsilon < 1.0):
            raise OptimizerError(f"forgetting epsilon must lie in (0, 1), got {epsilon}")
        lo, hi = bounds
        if not (0.0 < lo < hi < 1.0):
            raise OptimizerError(f"epsilon bounds must satisfy 0 < lo < hi < 1, got {bounds}")
        self.epsilon = float(epsilon)
        self.learn = bool(learn)
        self.epsilon_bounds = (float(lo), float(hi))

    @property
    def theta(self) -> FloatArray:
        """(1,) ``[log rate]`` when learned, else (0,)."""
        return np.array([np.log(_rate(self.epsilon))]) if self.learn else np.zeros(0)

    @property
    def bounds(self) -> FloatArray:
        """(1, 2) log bounds of the decay rate when learned, else (0, 2)."""
        if not self.learn:
            return np.zeros((0, 2))
        return np.log([[_rate(self.epsilon_bounds[0]), _rate(self.epsilon_bounds[1])]])

    def with_theta(self, theta: FloatArray) -> ForgettingKernel:
        """Return a copy with ``theta`` = ``[log rate]`` (ignored when not learned)."""
        theta = np.asarray(theta, dtype=float).reshape(-1)
        if not self.learn:
            return self
        if theta.shape != (1,):
            raise OptimizerError(f"forgetting kernel theta must have 1 entry, got {theta.shape}")
        epsilon = float(-np.expm1(-2.0 * np.exp(theta[0])))
        epsilon = min(max(epsilon, 1e-12), 1.0 - 1e-12)
        return ForgettingKernel(epsilon, True, self.epsilon_bounds)

    def _distance(self, A: FloatArray, B: FloatArray) -> FloatArray:
        a = np.asarray(A, dtype=float)[:, -1]
        b = np.asarray(B, dtype=float)[:, -1]
        return np.abs(a[:, None] - b[None, :])

    def __call__(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """(n, m) ``(1 - eps) ** (|t_a - t_b| / 2)`` of the last columns of A and B."""
        return np.exp(-_rate(self.epsilon) * self._distance(A, B))

    def diag(self, A: FloatArray) -> FloatArray:
        """(n,) ones: the time kernel leaves the prior variance unchanged."""
        return np.ones(len(A))

    def gradient(self, A: FloatArray) -> FloatArray:
        """(n, n, 1) ``d k / d log rate = -rate |i - j| k`` (or (n, n, 0) when fixed)."""
        if not self.learn:
            return np.zeros((len(A), len(A), 0))
        rate = _rate(self.epsilon)
        d = self._distance(A, A)
        return (-rate * d * np.exp(-rate * d))[..., None]


def time_aware_kernel(
    gait_kernel: SquaredExponential,
    epsilon: float | None = None,
) -> Product:
    """The gait kernel times a :class:`ForgettingKernel` on the trial index.

    Args:
        gait_kernel: the stationary kernel over the gait inputs (its ``dims`` must not include
            the trial-index column, which the optimiser appends last).
        epsilon: a fixed forgetting rate, or ``None`` to learn it (starting from 0.03).

    Returns:
        ``Product(gait_kernel, ForgettingKernel(...))`` with ``uses_trial_index`` true.
    """
    forgetting = (
        ForgettingKernel(0.03, learn=True) if epsilon is None else ForgettingKernel(epsilon, False)
    )
    return Product(gait_kernel, forgetting)


@dataclass(frozen=True)
class WearPrior:
    """The wear law of similar actuators, as a lifetime planner knows it.

    Health is the force factor ``(fa + (1 - fa) e^(-Q / Qa)) (fc + (1 - fc) e^(-Q / Qc))`` of a
    body (alpha times C) after wear charge Q (C); a trial at amplitude A wears
    ``w_ref (A / reference_v) ** (1 + voltage_exponent)``: charge grows with A (a linear RC) and
    the wear per coulomb as ``A ** voltage_exponent``. ``w_ref`` is measured as the trials go
    (the drive's current is logged).
    """

    alpha_scale_c: float
    alpha_floor: float
    capacitance_scale_c: float
    capacitance_floor: float
    voltage_exponent: float
    reference_v: float = STICTION_REFERENCE_V

    @classmethod
    def from_options(cls, options: PlantOptions) -> WearPrior:
        """The wear law of a plant with these options (its scales, floors and exponent)."""
        return cls(
            options.alpha_charge_scale_c,
            options.alpha_floor_frac,
            options.capacitance_charge_scale_c,
            options.capacitance_floor_frac,
            options.wear_voltage_exponent,
        )

    def health(self, wear_c: FloatArray | float) -> FloatArray:
        """Force factor (1 when fresh) after ``wear_c`` coulombs of wear charge."""
        alpha = wear_factor(wear_c, self.alpha_floor, self.alpha_scale_c)
        cap = wear_factor(wear_c, self.capacitance_floor, self.capacitance_scale_c)
        return np.asarray(alpha * cap, dtype=float)

    def wear_per_trial(self, amplitude_v: float, wear_ref_c: float) -> float:
        """Wear charge (C) of one trial at ``amplitude_v`` given ``wear_ref_c`` at the reference."""
        return float(wear_ref_c * (amplitude_v / self.reference_v) ** (1 + self.voltage_exponent))

    def lifetime_fraction(
        self, wear_now_c: float, amplitude_v: float, wear_ref_c: float, remaining: int
    ) -> float:
        """Mean over the ``remaining`` trials (this one included) of health relative to now,
        if every one ran at ``amplitude_v``: 1 without wear, smaller the more a trial wears."""
        if remaining < 1:
            raise OptimizerError(f"remaining trials must be >= 1, got {remaining}")
        w = self.wear_per_trial(amplitude_v, wear_ref_c)
        future = self.health(np.asarray(wear_now_c + w * np.arange(remaining), dtype=float))
        return float(np.mean(future) / self.health(wear_now_c))
