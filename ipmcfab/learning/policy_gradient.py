"""Finite-difference policy gradient (Kohl and Stone 2004; the paper's ref. 47), ask/tell.

From the current policy ``theta`` (d,), one iteration evaluates ``t`` random policies
``theta + s * epsilon`` with each ``s_j`` drawn from {-1, 0, +1}. For every parameter ``j`` the
scores are averaged over the policies with ``s_j = +1``, ``0`` and ``-1``; the adjustment is
``A_j = 0`` if the ``0`` group beats both others, else ``avg(+) - avg(-)``. The policy moves by
``eta * A / |A|`` (``eta`` (d,) in input units). Every evaluation is a trial: ``t`` trials per
step. The recommendation after any trial is the current policy ``theta``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.space import SearchSpace

__all__ = ["PolicyGradient"]

FloatArray = NDArray[np.float64]


class PolicyGradient:
    """Kohl and Stone's finite-difference policy gradient.

    Args:
        bounds: (d, 2) ``(lo, hi)`` per parameter.
        periodic: (d,) whether each parameter wraps (phases); non-periodic ones are clipped.
        initial: (d,) starting policy.
        epsilon: perturbation per parameter (scalar or (d,), input units). Assumption: 20 deg
            for phases, about the size the paper's model changes speed noticeably over.
        eta: step length along the normalised adjustment (scalar or (d,)). Assumption: 20 deg,
            equal to epsilon so a step goes as far as the gradient was measured.
        n_perturbations: ``t``, policies per gradient estimate (assumption: 8, enough to put
            about 8/3 policies in each of the +, 0, - groups of every parameter).
        seed: seed of the perturbations.
    """

    def __init__(
        self,
        bounds: Sequence[Sequence[float]],
        periodic: Sequence[bool] | None,
        initial: FloatArray | Sequence[float],
        epsilon: float | Sequence[float] = 20.0,
        eta: float | Sequence[float] = 20.0,
        n_perturbations: int = 8,
        seed: int = 0,
    ) -> None:
        self.space = SearchSpace.make(bounds, periodic)
        d = self.space.dim
        self.theta = self.space.check_points(np.asarray(initial, dtype=float)[None, :], "initial")[
            0
        ]
        self.epsilon = np.broadcast_to(np.asarray(epsilon, dtype=float), (d,)).copy()
        self.eta = np.broadcast_to(np.asarray(eta, dtype=float), (d,)).copy()
        if np.any(self.epsilon <= 0) or np.any(self.eta <= 0):
            raise OptimizerError("policy gradient epsilon and eta must be > 0")
        if n_perturbations < 2:
            raise OptimizerError(f"n_perturbations must be >= 2, got {n_perturbations}")
        self.n_perturbations = int(n_perturbations)
        self._rng = np.random.default_rng(seed)
        self._signs = np.zeros((0, d))
        self._scores: list[float] = []
        self._next = 0
        self._X: list[FloatArray] = []
        self._y: list[float] = []
        self.n_steps = 0

    def _move(self, X: FloatArray) -> FloatArray:
        lo, hi = self.space.bounds[:, 0], self.space.bounds[:, 1]
        wrapped = lo + np.mod(X - lo, self.space.width)
        return np.where(self.space.periodic, wrapped, np.clip(X, lo, hi))

    def ask(self) -> FloatArray:
        """The next perturbed policy to evaluate (d,)."""
        if self._next == len(self._signs):
            if self._signs.shape[0] and len(self._scores) < len(self._signs):
                raise OptimizerError("policy gradient: tell() each asked policy before asking more")
            draws = self._rng.integers(-1, 2, (self.n_perturbations, self.space.dim))
            self._signs = draws.astype(float)
            self._scores, self._next = [], 0
        x = self._move(self.theta + self._signs[self._next] * self.epsilon)
        self._next += 1
        return x

    def tell(self, x: FloatArray | Sequence[float], y: float) -> None:
        """Record the score ``y`` of the last asked policy ``x`` (d,)."""
        x_arr = self.space.check_points(np.asarray(x, dtype=float)[None, :], "x")[0]
        if not np.isfinite(y):
            raise OptimizerError("tell: y is NaN or infinite; report a finite measurement")
        if len(self._scores) >= self._next:
            raise OptimizerError("policy gradient: tell() must follow an ask()")
        self._scores.append(float(y))
        self._X.append(x_arr)
        self._y.append(float(y))
        if len(self._scores) == self.n_perturbations:
            self._step()

    def _step(self) -> None:
        scores = np.asarray(self._scores)
        groups = [self._signs == s for s in (1.0, 0.0, -1.0)]  # each (t, d)
        counts = [g.sum(axis=0) for g in groups]
        avgs = [
            np.where(c > 0, (g * scores[:, None]).sum(axis=0) / np.maximum(c, 1), np.nan)
            for g, c in zip(groups, counts, strict=True)
        ]
        plus, zero, minus = avgs
        adjust = np.where(np.isnan(plus) | np.isnan(minus), 0.0, plus - minus)
        zero_wins = ~np.isnan(zero) & (zero > np.fmax(plus, minus))
        adjust = np.where(zero_wins, 0.0, np.nan_to_num(adjust))
        # Normalise in epsilon units so parameters of different scales are comparable.
        norm = float(np.linalg.norm(adjust))
        if norm > 0:
            self.theta = self._move(self.theta + self.eta * adjust / norm)
        self.n_steps += 1
        self._next = len(self._signs)

    def recommend(self) -> FloatArray:
        """The current policy ``theta`` (d,)."""
        return self.theta.copy()

    @property
    def best(self) -> tuple[FloatArray, float]:
        """The best evaluated policy ``(x (d,), y)``."""
        if not self._y:
            raise OptimizerError("best: no observations yet")
        i = int(np.argmax(self._y))
        return self._X[i].copy(), self._y[i]
