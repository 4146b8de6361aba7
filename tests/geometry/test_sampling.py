"""Curve sampling: breaks become vertices, no sliver facets, spacing bounded."""

from __future__ import annotations

import math

import numpy as np

from ipmcfab.geometry.sampling import cyclic_in, samples_with_breaks


def test_breaks_are_vertices_and_steps_bounded() -> None:
    breaks = np.array([0.1234, 3.0, 6.2])
    t = samples_with_breaks(0.0, 2 * math.pi, 0.1, breaks, closed=True)
    assert np.all(np.isin(breaks, t))
    steps = np.diff(np.append(t, t[0] + 2 * math.pi))
    assert steps.max() <= 0.1 * (1 + 1 / 3) + 1e-12 and steps.min() > 0.1 / 4


def test_open_range_keeps_its_ends() -> None:
    t = samples_with_breaks(0.0, 1.0, 0.3, np.array([0.01, 0.5, 1.5]), closed=False)
    assert t[0] == 0.0 and t[-1] == 1.0 and 0.5 in t and 1.5 not in t


def test_cyclic_intervals_wrap() -> None:
    inside = cyclic_in(np.array([0.1, 6.2, 3.0]), np.array([-0.2]), np.array([0.3]), 2 * math.pi)
    assert inside[:, 0].tolist() == [True, True, False]  # 6.2 is -0.083 mod 2 pi
    inside = cyclic_in(np.array([6.2]), np.array([6.1]), np.array([6.5]), 2 * math.pi)
    assert inside[0, 0]
