"""Covariance functions for :class:`~ipmcfab.learning.gp.GaussianProcess`, pluggable.

A kernel is an object with hyperparameters stored in log space. The Gaussian process only uses
this interface, so any kernel written against :class:`Kernel` (for example a time-aware,
forgetting kernel that reads the trial index from an extra input column) plugs in unchanged:

- ``theta`` : (p,) float, log hyperparameters; ``bounds`` : (p, 2) float, their log bounds;
- ``with_theta(theta)`` returns a new kernel (kernels are immutable values);
- ``kernel(A, B)`` : (n, m) covariance of inputs ``A`` (n, d) and ``B`` (m, d);
- ``kernel.diag(A)`` : (n,) the diagonal of ``kernel(A, A)`` without forming it;
- ``kernel.gradient(A)`` : (n, n, p) derivative of ``kernel(A, A)`` with respect to ``theta``
  (the base class provides central differences; override it for an analytic one);
- ``uses_trial_index`` : if true, :class:`~ipmcfab.learning.bayesopt.BayesianOptimizer` appends
  the trial index (0, 1, 2, ... in the order of ``tell``) as the last input column, and puts
  the index of the next trial in that column for candidates.

The squared-exponential kernel of the paper's Eq. 11 (one length scale per input, "automatic
relevance determination") treats periodic inputs on the circle: for an input of period ``P`` the
difference ``d`` becomes the chord ``(P / pi) sin(pi d / P)``, which equals ``d`` for small
``d`` (so length scales keep their meaning) and is zero for ``d = P``. This is the SE kernel on
each angle mapped to ``(cos, sin)``, one length scale per angle (MacKay's periodic kernel), so
359 deg is next to 0 deg. The noise term of Eq. 11 belongs to the Gaussian process, not here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.errors import OptimizerError

__all__ = ["Kernel", "SquaredExponential", "Product"]

FloatArray = NDArray[np.float64]


class Kernel(ABC):
    """Base class of covariance functions; subclasses implement ``__call__``, ``theta``, ``bounds``
    and ``with_theta`` (``diag`` and ``gradient`` have generic defaults)."""

    #: Whether the kernel expects the trial index as its last input column.
    uses_trial_index: bool = False

    @property
    @abstractmethod
    def theta(self) -> FloatArray:
        """(p,) log hyperparameters."""

    @property
    @abstractmethod
    def bounds(self) -> FloatArray:
        """(p, 2) lower and upper bounds of ``theta`` (log space)."""

    @abstractmethod
    def with_theta(self, theta: FloatArray) -> Kernel:
        """Return a copy with log hyperparameters ``theta`` (p,)."""

    @abstractmethod
    def __call__(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """Covariance matrix (n, m) between inputs ``A`` (n, d) and ``B`` (m, d)."""

    def diag(self, A: FloatArray) -> FloatArray:
        """(n,) prior variance at each row of ``A`` (n, d)."""
        return np.array([self(a[None, :], a[None, :])[0, 0] for a in A], dtype=float)

    def gradient(self, A: FloatArray) -> FloatArray:
        """(n, n, p) derivative of ``self(A, A)`` with respect to ``theta`` (by differences)."""
        theta = self.theta
        step = 1e-6
        grads = []
        for j in range(theta.size):
            up, down = theta.copy(), theta.copy()
            up[j] += step
            down[j] -= step
            grads.append((self.with_theta(up)(A, A) - self.with_theta(down)(A, A)) / (2 * step))
        return np.stack(grads, axis=-1) if grads else np.zeros((len(A), len(A), 0))


class SquaredExponential(Kernel):
    """Eq. 11 without the noise term: ``sf2 * exp(-0.5 * sum_i (r_i / l_i)^2)``.

    Args:
        length_scales: (d,) positive, one per input column in ``dims`` (input units).
        signal_variance: sf^2, positive (output units squared).
        periods: (d,) period of each input (``None`` for a non-periodic input), input units.
        dims: which input columns the kernel reads (default: the first d).
        length_scale_bounds: (lo, hi) in input units, applied to every length scale.
        signal_variance_bounds: (lo, hi) for sf^2.
    """

    def __init__(
        self,
        length_scales: ArrayLike,
        signal_variance: float = 1.0,
        periods: Sequence[float | None] | None = None,
        dims: Sequence[int] | None = None,
        length_scale_bounds: tuple[float, float] = (1e-2, 1e2),
        signal_variance_bounds: tuple[float, float] = (1e-3, 1e3),
    ) -> None:
        ls = np.asarray(length_scales, dtype=float).reshape(-1)
        d = ls.size
        if d == 0 or not np.all(np.isfinite(ls)) or np.any(ls <= 0):
            raise OptimizerError(f"kernel length_scales must be positive and finite, got {ls}")
        if not np.isfinite(signal_variance) or signal_variance <= 0:
            raise OptimizerError(f"kernel signal_variance must be > 0, got {signal_variance}")
        per = [None] * d if periods is None else list(periods)
        if len(per) != d:
            raise OptimizerError(f"kernel periods has {len(per)} entries, length_scales has {d}")
        if any(p is not None and not (np.isfinite(p) and p > 0) for p in per):
            raise OptimizerError(f"kernel periods must be positive or None, got {per}")
        cols = list(range(d)) if dims is None else [int(i) for i in dims]
        if len(cols) != d:
            raise OptimizerError(f"kernel dims has {len(cols)} entries, length_scales has {d}")
        for lo, hi, name in (
            (*length_scale_bounds, "length_scale_bounds"),
            (*signal_variance_bounds, "signal_variance_bounds"),
        ):
            if not (0 < lo < hi):
                raise OptimizerError(f"kernel {name} must satisfy 0 < lo < hi, got ({lo}, {hi})")
        self._log_ls = np.log(ls)
        self._log_sf2 = float(np.log(signal_variance))
        self.periods: tuple[float | None, ...] = tuple(None if p is None else float(p) for p in per)
        self._periodic = np.array([p is not None for p in per])
        self._any_periodic = bool(self._periodic.any())
        self._period = np.array([1.0 if p is None else float(p) for p in per])
        self._memo: list[FloatArray] = []
        self.dims: tuple[int, ...] = tuple(cols)
        self.length_scale_bounds = (float(length_scale_bounds[0]), float(length_scale_bounds[1]))
        self.signal_variance_bounds = (
            float(signal_variance_bounds[0]),
            float(signal_variance_bounds[1]),
        )

    @property
    def length_scales(self) -> FloatArray:
        """(d,) length scales in input units."""
        return np.exp(self._log_ls)

    @property
    def signal_variance(self) -> float:
        """sf^2 of Eq. 11."""
        return float(np.exp(self._log_sf2))

    @property
    def theta(self) -> FloatArray:
        """(d + 1,) ``[log l_1, ..., log l_d, log sf^2]``."""
        return np.append(self._log_ls, self._log_sf2)

    @property
    def bounds(self) -> FloatArray:
        """(d + 1, 2) log bounds of ``theta``."""
        ls = np.log(self.length_scale_bounds)
        sf = np.log(self.signal_variance_bounds)
        return np.vstack([np.tile(ls, (self._log_ls.size, 1)), sf[None, :]])

    def with_theta(self, theta: FloatArray) -> SquaredExponential:
        """Return a copy with ``theta`` = ``[log l_1, ..., log l_d, log sf^2]``."""
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (self._log_ls.size + 1,):
            raise OptimizerError(f"kernel theta must have {self._log_ls.size + 1} entries")
        other = SquaredExponential(
            np.exp(theta[:-1]),
            float(np.exp(theta[-1])),
            self.periods,
            self.dims,
            self.length_scale_bounds,
            self.signal_variance_bounds,
        )
        other._memo = self._memo
        return other

    def _differences(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """(n, m, d) chord-or-plain differences of the kernel's columns (theta-free, memoised).

        The likelihood maximisation calls the kernel many times on the same training inputs
        with different length scales; the differences do not depend on them, so the last pair
        of inputs is remembered (by identity) and shared with the kernels ``with_theta`` makes.
        """
        memo = self._memo
        if memo and memo[0] is A and memo[1] is B:
            return memo[2]
        a = np.asarray(A, dtype=float)[:, self.dims]
        b = np.asarray(B, dtype=float)[:, self.dims]
        diff = a[:, None, :] - b[None, :, :]
        if self._any_periodic:
            # Chord on the circle of circumference `period`: equals diff for small diff.
            chord = (self._period / np.pi) * np.sin(np.pi * diff / self._period)
            diff = np.where(self._periodic, chord, diff)
        memo[:] = [A, B, diff]
        return diff

    def _scaled_differences(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """(n, m, d) differences divided by the length scales."""
        return self._differences(A, B) / self.length_scales

    def __call__(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """(n, m) covariance between rows of ``A`` (n, >= d) and ``B`` (m, >= d)."""
        r = self._scaled_differences(A, B)
        return self.signal_variance * np.exp(-0.5 * np.einsum("nmd,nmd->nm", r, r))

    def diag(self, A: FloatArray) -> FloatArray:
        """(n,) prior variance: sf^2 everywhere."""
        return np.full(len(A), self.signal_variance)

    def gradient(self, A: FloatArray) -> FloatArray:
        """(n, n, d + 1) analytic derivative with respect to ``theta``.

        With ``K = sf2 exp(-0.5 sum r_i^2)`` and ``r_i = u_i / l_i``:
        ``dK/dlog l_i = K r_i^2`` and ``dK/dlog sf2 = K``.
        """
        r = self._scaled_differences(A, A)
        K = self.signal_variance * np.exp(-0.5 * np.einsum("nmd,nmd->nm", r, r))
        return np.concatenate([K[..., None] * r**2, K[..., None]], axis=-1)


class Product(Kernel):
    """The product of two kernels (``k1(A, B) * k2(A, B)``), for example a squared-exponential
    kernel on the gait inputs times a forgetting kernel on the trial-index column."""

    def __init__(self, first: Kernel, second: Kernel) -> None:
        self.first = first
        self.second = second
        self.uses_trial_index = first.uses_trial_index or second.uses_trial_index

    @property
    def theta(self) -> FloatArray:
        """(p1 + p2,) log hyperparameters of the first kernel then the second."""
        return np.concatenate([self.first.theta, self.second.theta])

    @property
    def bounds(self) -> FloatArray:
        """(p1 + p2, 2) log bounds."""
        return np.vstack([self.first.bounds, self.second.bounds])

    def with_theta(self, theta: FloatArray) -> Product:
        """Return a copy with log hyperparameters ``theta`` (p1 + p2,)."""
        p1 = self.first.theta.size
        return Product(self.first.with_theta(theta[:p1]), self.second.with_theta(theta[p1:]))

    def __call__(self, A: FloatArray, B: FloatArray) -> FloatArray:
        """(n, m) elementwise product of the two covariances."""
        return self.first(A, B) * self.second(A, B)

    def diag(self, A: FloatArray) -> FloatArray:
        """(n,) product of the two diagonals."""
        return self.first.diag(A) * self.second.diag(A)

    def gradient(self, A: FloatArray) -> FloatArray:
        """(n, n, p1 + p2) product rule."""
        k1, k2 = self.first(A, A), self.second(A, A)
        g1, g2 = self.first.gradient(A), self.second.gradient(A)
        return np.concatenate([g1 * k2[..., None], g2 * k1[..., None]], axis=-1)
