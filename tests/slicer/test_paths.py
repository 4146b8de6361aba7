"""Paths derived from a path (reversed, rotated, thinned) are paths the checks would accept."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.slicer.paths import ExtrusionPath


def _checked(path: ExtrusionPath) -> ExtrusionPath:
    """The same arrays through the checking constructor (raises if they are malformed)."""
    return ExtrusionPath(path.points, path.widths, path.role, path.closed)


@given(
    st.integers(min_value=2, max_value=12),
    st.integers(min_value=0, max_value=10**6),
    st.booleans(),
)
def test_derived_paths_pass_the_checks(n: int, seed: int, closed: bool) -> None:
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 5, (n, 2))
    if closed:
        points = np.vstack([points, points[:1]])
    path = ExtrusionPath(points, rng.uniform(0.2, 0.6, len(points) - 1), "perimeter", closed)
    derived = [path.reversed(), path.without_short_segments(0.5)]
    if closed:
        derived += [path.starting_at(k) for k in range(len(points) - 1)]
    for d in derived:
        again = _checked(d)
        assert np.array_equal(again.points, d.points) and np.array_equal(again.widths, d.widths)
        assert (again.role, again.closed) == (d.role, d.closed)
    assert np.array_equal(path.reversed().points, points[::-1])


def test_from_valid_equals_the_checked_constructor() -> None:
    points, widths = np.array([[0.0, 0.0], [1.0, 0.5]]), np.array([0.45])
    fast = ExtrusionPath.from_valid(points, widths, "solid_infill", False)
    slow = ExtrusionPath(points, widths, "solid_infill")
    assert (fast.points is slow.points, fast.widths is slow.widths) == (True, True)
    assert (fast.role, fast.closed, fast.start.tolist(), fast.end.tolist()) == (
        slow.role,
        slow.closed,
        slow.start.tolist(),
        slow.end.tolist(),
    )
    assert fast.lengths_mm.tolist() == slow.lengths_mm.tolist()
    with pytest.raises(ValueError, match="widths"):
        ExtrusionPath(points, np.array([0.45, 0.45]), "solid_infill")
