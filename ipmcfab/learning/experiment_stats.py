"""Verdicts with bootstrap intervals: is method A faster than method B, or can the runs not say?

A comparison works on convergence curves: for each run, the noise-free value of its
recommendation after every evaluation, as a fraction of the optimum. Three criteria, each
with a paired bootstrap over runs (a run of A and a run of B with the same seed and initial
gait are resampled together; 95 % percentile interval, :data:`N_BOOTSTRAP` resamples from a
fixed seed, so the same runs always give the same verdict):

- **median evaluations to 90 % and to 95 %** of the optimum: the claim is
  ``median_A < factor x median_B`` (or ``<=``). A run that never reaches the level is
  censored: its count is only known to exceed the budget, so each resample's median is bounded
  below (censored runs at ``budget + 1``) and above (at infinity), and the interval of the
  difference runs from the lowest of the lower bounds to the highest of the upper bounds. A
  censored median of A can then never support the claim.
- **area under the convergence curve**: A's mean fraction over its first ``n`` evaluations
  against B's over its first ``n / factor`` (so "half the evaluations" compares A at ``n`` with
  B at ``2 n``), ``n`` the largest horizon both budgets allow.

Each criterion is judged on its interval: "holds" if the whole interval is on the claim's
side of the line, "does not hold" if none of it is, "undecided" if it straddles the line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import OptimizerError

__all__ = [
    "HOLDS",
    "DOES_NOT_HOLD",
    "UNDECIDED",
    "N_BOOTSTRAP",
    "CONFIDENCE",
    "Interval",
    "Criterion",
    "first_hits",
    "format_count",
    "censored_median",
    "bootstrap_median",
    "bootstrap_fraction",
    "compare_medians",
    "compare_areas",
    "judge",
    "combine_criteria",
    "combine_all",
]

FloatArray = NDArray[np.float64]

HOLDS = "holds"
DOES_NOT_HOLD = "does not hold"
UNDECIDED = "undecided"
#: assumption: 2000 resamples put the Monte Carlo error of a 95 % percentile bound well below
#: one evaluation for the 20-60 runs compared here.
N_BOOTSTRAP = 2000
#: Two-sided coverage of every interval.
CONFIDENCE = 0.95
#: Seed of the resampling (fixed: the same runs always give the same interval).
BOOTSTRAP_SEED = 20191205


@dataclass(frozen=True)
class Interval:
    """A point estimate and its bootstrap interval (``low`` may be -inf, ``high`` inf)."""

    point: float
    low: float
    high: float


@dataclass(frozen=True)
class Criterion:
    """One criterion of one comparison: what was measured and its outcome.

    ``difference`` is signed so that the claim is ``difference < 0`` (or ``<= 0`` when not
    strict): A's median minus factor x B's, or B's area minus A's.
    """

    name: str
    a: Interval
    b: Interval
    difference: Interval
    strict: bool
    outcome: str


def first_hits(fractions: FloatArray, level: float) -> NDArray[np.int64]:
    """(n_runs,) first evaluation (1-based) whose fraction reaches ``level``; budget + 1 if none.

    Args:
        fractions: (n_runs, budget) recommended value / optimum after each evaluation.
        level: e.g. 0.95.
    """
    f = np.atleast_2d(np.asarray(fractions, dtype=float))
    reached = f >= level
    hits = np.where(reached.any(axis=1), reached.argmax(axis=1) + 1, f.shape[1] + 1)
    return np.asarray(hits, dtype=np.int64)


def format_count(value: float, budget: int) -> str:
    """An evaluation count as text: ``>budget`` for a run (or bound) past the budget."""
    return f">{budget}" if value > budget else f"{value:g}"


def censored_median(hits: NDArray[np.int64], budget: int) -> tuple[float, float]:
    """Bounds of the median of ``hits`` when ``budget + 1`` means "more than budget":
    (censored counted as budget + 1, censored counted as infinity)."""
    h = np.asarray(hits, dtype=float)
    upper = np.where(h > budget, np.inf, h)
    return float(np.median(h)), float(np.median(upper))


def _median_bounds(hits: NDArray[np.int64], budget: int) -> tuple[FloatArray, FloatArray]:
    """Row-wise :func:`censored_median` of (n_boot, n_runs) resampled hits."""
    h = np.asarray(hits, dtype=float)
    return np.median(h, axis=1), np.median(np.where(h > budget, np.inf, h), axis=1)


def _indices(n_units: int, n_boot: int) -> NDArray[np.int64]:
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    return rng.integers(0, n_units, size=(n_boot, n_units))


def _tails() -> tuple[float, float]:
    alpha = (1.0 - CONFIDENCE) / 2.0
    return alpha, 1.0 - alpha


def _interval(point: float, low_samples: FloatArray, high_samples: FloatArray) -> Interval:
    lo_q, hi_q = _tails()
    # "lower" / "higher" never interpolate (so an infinite bound stays infinite) and round
    # outwards: the interval is never narrower than the percentile one.
    low = float(np.quantile(low_samples, lo_q, method="lower"))
    high = float(np.quantile(high_samples, hi_q, method="higher"))
    return Interval(point, low, high)


def bootstrap_median(hits: NDArray[np.int64], budget: int, n_boot: int = N_BOOTSTRAP) -> Interval:
    """Median evaluations to a level with its interval (censored runs at ``budget + 1``, so a
    bound above the budget reads "more than budget")."""
    h = np.asarray(hits, dtype=float)
    idx = _indices(len(h), n_boot)
    samples = np.median(h[idx], axis=1)
    return _interval(float(np.median(h)), samples, samples)


def bootstrap_fraction(reached: NDArray[np.bool_], n_boot: int = N_BOOTSTRAP) -> Interval:
    """Fraction of runs that reached a level, with its interval."""
    r = np.asarray(reached, dtype=float)
    idx = _indices(len(r), n_boot)
    samples = r[idx].mean(axis=1)
    return _interval(float(r.mean()), samples, samples)


def judge(difference: Interval, strict: bool) -> str:
    """Outcome of the claim ``difference < 0`` (``<= 0`` if not strict) from its interval."""
    if strict:
        if difference.high < 0:
            return HOLDS
        return DOES_NOT_HOLD if difference.low >= 0 else UNDECIDED
    if difference.high <= 0:
        return HOLDS
    return DOES_NOT_HOLD if difference.low > 0 else UNDECIDED


def _check_pairs(a: FloatArray, b: FloatArray) -> None:
    if a.shape[0] != b.shape[0] or a.shape[0] == 0:
        raise OptimizerError(
            f"a paired comparison needs the same number of runs on each side, got "
            f"{a.shape[0]} and {b.shape[0]}"
        )


def compare_medians(
    a: FloatArray,
    b: FloatArray,
    level: float,
    factor: float = 1.0,
    strict: bool = True,
    n_boot: int = N_BOOTSTRAP,
) -> Criterion:
    """Claim: A's median evaluations to ``level`` is below ``factor`` x B's.

    Args:
        a, b: (n_runs, budget) fractions of the optimum after each evaluation; row i of
            ``a`` is paired with row i of ``b`` (same seed and start).
        level: fraction of the optimum (0.9, 0.95).
        factor: 0.5 for "at most half".
        strict: ``<`` rather than ``<=``.
    """
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    _check_pairs(a, b)
    budget_a, budget_b = a.shape[1], b.shape[1]
    hits_a, hits_b = first_hits(a, level), first_hits(b, level)
    idx = _indices(len(hits_a), n_boot)
    a_lo, a_hi = _median_bounds(hits_a[idx], budget_a)
    b_lo, b_hi = _median_bounds(hits_b[idx], budget_b)
    lo, hi = a_lo - factor * b_hi, a_hi - factor * b_lo
    point_a, _ = censored_median(hits_a, budget_a)
    point_b, _ = censored_median(hits_b, budget_b)
    # The point estimate takes censored runs at budget + 1 (the table's convention).
    difference = _interval(point_a - factor * point_b, lo, hi)
    return Criterion(
        name=f"median evaluations to {level * 100:g} %",
        a=bootstrap_median(hits_a, budget_a, n_boot),
        b=bootstrap_median(hits_b, budget_b, n_boot),
        difference=difference,
        strict=strict,
        outcome=judge(difference, strict),
    )


def compare_areas(
    a: FloatArray, b: FloatArray, factor: float = 1.0, n_boot: int = N_BOOTSTRAP
) -> Criterion:
    """Claim: A's mean fraction over its first ``n`` evaluations exceeds B's over its first
    ``n / factor`` (``n`` as large as both budgets allow). Strict."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    _check_pairs(a, b)
    n = min(a.shape[1], int(np.floor(b.shape[1] * factor)))
    n_b = int(round(n / factor))
    if n < 1 or n_b < 1 or n_b > b.shape[1]:
        raise OptimizerError(f"no common horizon for budgets {a.shape[1]} and {b.shape[1]}")
    area_a = a[:, :n].mean(axis=1)
    area_b = b[:, :n_b].mean(axis=1)
    idx = _indices(len(area_a), n_boot)
    diff_samples = area_b[idx].mean(axis=1) - area_a[idx].mean(axis=1)
    difference = _interval(float(area_b.mean() - area_a.mean()), diff_samples, diff_samples)
    return Criterion(
        name=f"area under the curve ({n} vs {n_b} evaluations)",
        a=_interval(float(area_a.mean()), *(2 * (area_a[idx].mean(axis=1),))),
        b=_interval(float(area_b.mean()), *(2 * (area_b[idx].mean(axis=1),))),
        difference=difference,
        strict=True,
        outcome=judge(difference, True),
    )


def combine_criteria(outcomes: Sequence[str]) -> str:
    """Several criteria of one claim: holds if all hold, does not hold if none holds and one
    does not, else undecided (the criteria disagree or cannot tell)."""
    if all(o == HOLDS for o in outcomes):
        return HOLDS
    if DOES_NOT_HOLD in outcomes and HOLDS not in outcomes:
        return DOES_NOT_HOLD
    return UNDECIDED


def combine_all(outcomes: Sequence[str]) -> str:
    """A claim that must hold in every case (every noise level): holds if all hold, does not
    hold if any does not, else undecided."""
    if DOES_NOT_HOLD in outcomes:
        return DOES_NOT_HOLD
    return HOLDS if all(o == HOLDS for o in outcomes) else UNDECIDED
