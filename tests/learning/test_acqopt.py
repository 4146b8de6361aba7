"""The acquisition optimiser: finds known maxima, wraps periodic inputs, is reproducible."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acqopt import maximize_acquisition
from ipmcfab.learning.space import circular_distance_deg


def test_finds_a_maximum_next_to_the_wrap_point() -> None:
    # Peak at 359.5 deg on the first input, at 0.7 on the second (not periodic).
    def f(X: np.ndarray) -> np.ndarray:
        return np.cos(np.radians(X[:, 0] - 359.5)) - 10 * (X[:, 1] - 0.7) ** 2

    found = maximize_acquisition(f, [(0, 360), (0, 1)], [True, False], seed=1, n_raw=64)
    assert circular_distance_deg(found.x[0], 359.5) < 0.5
    assert found.x[1] == pytest.approx(0.7, abs=1e-3)
    assert 0 <= found.x[0] < 360


def test_maximum_on_a_bound_stays_inside() -> None:
    found = maximize_acquisition(lambda X: X.sum(axis=1), [(-1, 2), (3, 4)], seed=0, n_raw=32)
    np.testing.assert_allclose(found.x, [2.0, 4.0], atol=1e-9)


def test_narrow_peak_is_found_from_best_points() -> None:
    peak = np.array([0.123, 0.456, 0.789, 0.321])

    def f(X: np.ndarray) -> np.ndarray:
        return np.exp(-0.5 * np.sum((X - peak) ** 2, axis=1) / 0.01**2)

    found = maximize_acquisition(f, [(0, 1)] * 4, seed=0, n_raw=64, best_points=peak[None] + 0.01)
    np.testing.assert_allclose(found.x, peak, atol=1e-4)


def test_same_seed_same_answer() -> None:
    def f(X: np.ndarray) -> np.ndarray:
        return np.sin(7 * X[:, 0]) * np.cos(5 * X[:, 1])

    a = maximize_acquisition(f, [(0, 1)] * 2, seed=3)
    b = maximize_acquisition(f, [(0, 1)] * 2, seed=3)
    np.testing.assert_array_equal(a.x, b.x)


def test_bad_bounds() -> None:
    with pytest.raises(OptimizerError, match="lo >= hi"):
        maximize_acquisition(lambda X: X[:, 0], [(1, 1)])
