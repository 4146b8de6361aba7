"""Maximise an acquisition function over a box whose inputs may be periodic.

The optimiser knows only a vectorised function ``f(X (n, d)) -> (n,)`` and the bounds: it never
sees the model. It evaluates a scrambled Sobol design (scipy.stats.qmc) together with the given
"best points" and small perturbations of them in one batch, keeps the best few as starts, and
polishes all starts at once with L-BFGS-B on the sum of their values (the starts do not interact,
so the joint gradient is the stack of each start's gradient). Gradients are central differences,
evaluated for all starts and dimensions in one batch. Periodic inputs are left unbounded during
the polish and wrapped into ``[lo, hi)`` before every evaluation, so an optimum at 359 deg can be
approached from 0 deg.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from scipy.stats import qmc

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.space import check_bounds

__all__ = ["AcquisitionOptimum", "maximize_acquisition"]

FloatArray = NDArray[np.float64]

# Central-difference step in the unit cube: well above float round-off of a GP posterior, well
# below any length scale the likelihood maximisation allows (assumption).
_STEP = 1e-5


@dataclass(frozen=True)
class AcquisitionOptimum:
    """Where the acquisition is largest: ``x`` (d,) in input units, ``value``, evaluations used."""

    x: FloatArray
    value: float
    n_evaluations: int


def _to_inputs(U: FloatArray, bounds: FloatArray, periodic: NDArray[np.bool_]) -> FloatArray:
    """Unit-cube coordinates (n, d) -> inputs, wrapping periodic columns into [lo, hi)."""
    U = np.where(periodic, np.mod(U, 1.0), U)
    return bounds[:, 0] + U * (bounds[:, 1] - bounds[:, 0])


def maximize_acquisition(
    acquisition: Callable[[FloatArray], FloatArray],
    bounds: ArrayLike,
    periodic: ArrayLike | None = None,
    seed: int | np.random.Generator = 0,
    best_points: FloatArray | None = None,
    n_raw: int = 512,
    n_starts: int = 8,
    max_polish_iterations: int = 60,
) -> AcquisitionOptimum:
    """Find the input with the largest acquisition value.

    Args:
        acquisition: vectorised ``f(X (n, d)) -> (n,)`` to maximise.
        bounds: (d, 2) ``(lo, hi)`` of each input.
        periodic: (d,) whether each input wraps around (``lo`` == ``hi``).
        seed: seed or generator of the Sobol scrambling and perturbations.
        best_points: (k, d) inputs to start from besides the Sobol design (e.g. the best
            observations), each also perturbed by 5 % of the range.
        n_raw: size of the Sobol design (rounded up to a power of two).
        n_starts: how many of the best raw candidates are polished.
        max_polish_iterations: L-BFGS-B iteration limit of the joint polish.

    Returns:
        The best point found, its value and the number of acquisition evaluations.
    """
    b, per = check_bounds(bounds, periodic)
    d = len(b)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    m = max(1, int(np.ceil(np.log2(max(2, n_raw)))))
    raw = qmc.Sobol(d, scramble=True, seed=rng).random_base2(m)
    if best_points is not None and len(best_points):
        best = (np.atleast_2d(np.asarray(best_points, dtype=float)) - b[:, 0]) / (b[:, 1] - b[:, 0])
        jitter = best + rng.normal(0.0, 0.05, best.shape)
        extra = np.vstack([best, jitter])
        extra = np.where(per, np.mod(extra, 1.0), np.clip(extra, 0.0, 1.0))
        raw = np.vstack([raw, extra])
    values = np.asarray(acquisition(_to_inputs(raw, b, per)), dtype=float)
    if values.shape != (len(raw),):
        raise OptimizerError(f"acquisition returned shape {values.shape}, expected ({len(raw)},)")
    values = np.where(np.isfinite(values), values, -np.inf)
    n_evaluations = len(raw)
    order = np.argsort(-values, kind="stable")[: max(1, n_starts)]
    starts = raw[order]
    k = len(starts)

    lower = np.where(per, -np.inf, 0.0)
    upper = np.where(per, np.inf, 1.0)
    eye = np.eye(d) * _STEP

    def objective(flat: FloatArray) -> tuple[float, FloatArray]:
        nonlocal n_evaluations
        U = flat.reshape(k, d)
        plus = np.clip(U[:, None, :] + eye, lower, upper)  # (k, d, d)
        minus = np.clip(U[:, None, :] - eye, lower, upper)
        batch = np.vstack([U, plus.reshape(-1, d), minus.reshape(-1, d)])
        f = np.asarray(acquisition(_to_inputs(batch, b, per)), dtype=float)
        n_evaluations += len(batch)
        f = np.where(np.isfinite(f), f, -1e300)
        f0 = f[:k]
        fp = f[k : k + k * d].reshape(k, d)
        fm = f[k + k * d :].reshape(k, d)
        width = np.einsum("kjj->kj", plus - minus)
        grad = np.where(width > 0, (fp - fm) / np.where(width > 0, width, 1.0), 0.0)
        return float(-f0.sum()), -grad.reshape(-1)

    result = minimize(
        objective,
        starts.reshape(-1),
        jac=True,
        method="L-BFGS-B",
        bounds=list(zip(np.tile(lower, k), np.tile(upper, k), strict=True)),
        options={"maxiter": max_polish_iterations},
    )
    polished = result.x.reshape(k, d)
    candidates = np.vstack([polished, starts])
    final = np.asarray(acquisition(_to_inputs(candidates, b, per)), dtype=float)
    n_evaluations += len(candidates)
    final = np.where(np.isfinite(final), final, -np.inf)
    i = int(np.argmax(final))
    x = _to_inputs(candidates[i : i + 1], b, per)[0]
    return AcquisitionOptimum(x=x, value=float(final[i]), n_evaluations=n_evaluations)
