"""Sampling a curve parameter so that region boundaries fall exactly on vertices."""

from __future__ import annotations

import numpy as np

__all__ = ["samples_with_breaks", "cyclic_in"]


def samples_with_breaks(
    start: float, stop: float, max_step: float, breaks: np.ndarray, closed: bool
) -> np.ndarray:
    """Ascending samples of [start, stop) (closed) or [start, stop] with ``breaks`` included.

    start, stop : parameter range; max_step : largest spacing of the uniform samples.
    breaks : (k,) parameters that must be vertices (wrapped into the range when ``closed``).
    Uniform samples closer than a third of a step to a break are dropped, so that no facet is
    a sliver that a boolean would collapse.
    """
    span = stop - start
    n = max(3, int(np.ceil(span / max_step)))
    step = span / n
    uniform = start + step * np.arange(n if closed else n + 1)
    breaks = np.asarray(breaks, dtype=float)
    if closed:
        breaks = start + (breaks - start) % span
    else:
        breaks = breaks[(breaks > start) & (breaks < stop)]
    if breaks.size:
        gap = np.abs(uniform[:, None] - breaks[None, :])
        if closed:
            gap = np.minimum(gap, span - gap)
        keep = gap.min(axis=1) > step / 3
        if not closed:
            keep[[0, -1]] = True
        uniform = uniform[keep]
    merged = np.unique(np.concatenate([uniform, breaks]))
    return merged


def cyclic_in(
    values: np.ndarray, lower: np.ndarray, upper: np.ndarray, period: float
) -> np.ndarray:
    """Boolean (n, k): whether each value (n,) lies in each cyclic interval [lower, upper) (k,)."""
    values = np.asarray(values, dtype=float)[:, None]
    lower = np.asarray(lower, dtype=float)[None, :]
    width = np.asarray(upper, dtype=float)[None, :] - lower
    return (values - lower) % period < width
