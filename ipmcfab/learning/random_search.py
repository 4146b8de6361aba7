"""Uniform random search, the reference every optimiser should beat (ask/tell)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.space import SearchSpace

__all__ = ["RandomSearch"]

FloatArray = NDArray[np.float64]


class RandomSearch:
    """Independent uniform draws in the box; recommends the best observation.

    Args:
        bounds: (d, 2) ``(lo, hi)`` per input.
        periodic: (d,) periodic inputs (only used to wrap told points).
        seed: seed of the draws.
    """

    def __init__(
        self,
        bounds: Sequence[Sequence[float]],
        periodic: Sequence[bool] | None = None,
        seed: int = 0,
    ) -> None:
        self.space = SearchSpace.make(bounds, periodic)
        self._rng = np.random.default_rng(seed)
        self._X = np.zeros((0, self.space.dim))
        self._y = np.zeros(0)

    def ask(self) -> FloatArray:
        """A uniform random input (d,)."""
        return self.space.bounds[:, 0] + self._rng.random(self.space.dim) * self.space.width

    def tell(self, x: FloatArray | Sequence[float], y: float) -> None:
        """Record one observation."""
        x_arr = self.space.check_points(np.asarray(x, dtype=float)[None, :], "x")
        if not np.isfinite(y):
            raise OptimizerError("tell: y is NaN or infinite; report a finite measurement")
        self._X = np.vstack([self._X, x_arr])
        self._y = np.append(self._y, float(y))

    @property
    def best(self) -> tuple[FloatArray, float]:
        """The best observation ``(x (d,), y)``."""
        if not len(self._y):
            raise OptimizerError("best: no observations yet")
        i = int(np.argmax(self._y))
        return self._X[i].copy(), float(self._y[i])

    def recommend(self) -> FloatArray:
        """The best observed input (d,)."""
        return self.best[0]
