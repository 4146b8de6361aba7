"""The search space of an optimiser: a box of inputs, some of them periodic (phases).

Optimisers and their Gaussian processes work in the unit cube: input ``i`` is mapped to
``(x_i - lo_i) / (hi_i - lo_i)``, so a periodic input (``lo`` and ``hi`` the same angle, e.g.
0 and 360 deg) has period 1 there, and kernels written for the unit cube have scale-free length
scales.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.errors import OptimizerError

__all__ = ["SearchSpace", "check_bounds", "circular_distance_deg"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def check_bounds(bounds: ArrayLike, periodic: ArrayLike | None) -> tuple[FloatArray, BoolArray]:
    """Validate ``bounds`` (d, 2) and ``periodic`` (d,); returns them as arrays.

    Raises:
        OptimizerError: non-finite bounds, lo >= hi, or a ``periodic`` of the wrong length.
    """
    try:
        b = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise OptimizerError(f"bounds must be a list of (lo, hi) pairs: {exc}") from exc
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise OptimizerError(f"bounds must be a list of (lo, hi) pairs, got shape {b.shape}")
    if not np.all(np.isfinite(b)):
        raise OptimizerError("bounds must be finite numbers")
    bad = np.flatnonzero(b[:, 0] >= b[:, 1])
    if bad.size:
        i = int(bad[0])
        raise OptimizerError(
            f"bounds[{i}] = ({b[i, 0]:g}, {b[i, 1]:g}) has lo >= hi: give (lo, hi) with lo < hi"
        )
    per = np.zeros(len(b), dtype=bool) if periodic is None else np.asarray(periodic, dtype=bool)
    if per.shape != (len(b),):
        raise OptimizerError(f"periodic has {per.size} entries, bounds has {len(b)}: give one each")
    return b, per


def circular_distance_deg(a: FloatArray, b: FloatArray) -> FloatArray:
    """Elementwise shortest angular distance between ``a`` and ``b`` (deg), in [0, 180]."""
    d = np.mod(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), 360.0)
    return np.asarray(np.minimum(d, 360.0 - d), dtype=float)


@dataclass(frozen=True)
class SearchSpace:
    """A validated box: ``bounds`` (d, 2) and ``periodic`` (d,)."""

    bounds: FloatArray
    periodic: BoolArray

    @classmethod
    def make(cls, bounds: ArrayLike, periodic: ArrayLike | None = None) -> SearchSpace:
        """Validate and build (see :func:`check_bounds`)."""
        b, per = check_bounds(bounds, periodic)
        return cls(bounds=b, periodic=per)

    @property
    def dim(self) -> int:
        """Number of inputs d."""
        return len(self.bounds)

    @property
    def width(self) -> FloatArray:
        """(d,) ``hi - lo``."""
        return self.bounds[:, 1] - self.bounds[:, 0]

    def to_unit(self, X: FloatArray) -> FloatArray:
        """Inputs (n, d) -> unit cube (n, d); periodic columns wrapped into [0, 1)."""
        U = (np.asarray(X, dtype=float) - self.bounds[:, 0]) / self.width
        return np.where(self.periodic, np.mod(U, 1.0), U)

    def from_unit(self, U: FloatArray) -> FloatArray:
        """Unit cube (n, d) -> inputs (n, d); periodic columns wrapped into [lo, hi)."""
        U = np.where(self.periodic, np.mod(np.asarray(U, dtype=float), 1.0), U)
        return self.bounds[:, 0] + U * self.width

    def check_points(self, X: FloatArray, name: str = "x") -> FloatArray:
        """Validate observations (n, d): right width, finite, inside the non-periodic bounds.

        Periodic columns are wrapped into [lo, hi) (370 deg is 10 deg). Returns the (n, d) array.
        """
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise OptimizerError(
                f"{name} must have {self.dim} values per point (one per bound), got shape "
                f"{X.shape[1:] if X.ndim == 2 else X.shape}"
            )
        if not np.all(np.isfinite(X)):
            raise OptimizerError(f"{name} contains NaN or infinite values")
        lo, hi = self.bounds[:, 0], self.bounds[:, 1]
        outside = ~self.periodic & ((X < lo) | (X > hi))
        if np.any(outside):
            row, col = (int(v[0]) for v in np.nonzero(outside))
            raise OptimizerError(
                f"{name}[{col}] = {X[row, col]:g} is outside its bounds ({lo[col]:g}, {hi[col]:g})"
            )
        return np.where(self.periodic, lo + np.mod(X - lo, self.width), X)
