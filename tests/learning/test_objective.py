"""Gait objectives: body 1 fixed at 0 deg, the paper's noise, the grid optimum."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.objective import GaitObjective, full_phases, grid_optimum, noise_std


def _speed(P: np.ndarray) -> np.ndarray:
    assert np.all(P[:, 0] == 0.0)  # body 1 is the reference
    r = np.radians(P[:, 1:] - np.array([200.0, 33.0]))
    return 2.0 + np.cos(r[:, 0]) + 0.5 * np.cos(r[:, 1])


def test_full_phases_prepends_body_one() -> None:
    np.testing.assert_array_equal(full_phases(np.array([10.0, 20.0])), [[0.0, 10.0, 20.0]])


def test_noise_std_is_best_over_snr() -> None:
    assert noise_std(3.0, 10.0) == pytest.approx(0.3)
    assert noise_std(3.0, float("inf")) == 0.0
    with pytest.raises(OptimizerError):
        noise_std(3.0, 0.0)


def test_measure_adds_noise_of_the_requested_size() -> None:
    objective = GaitObjective(_speed, 2, noise_std_cm_min=0.2)
    X = np.tile([[200.0, 33.0]], (20000, 1))
    y = objective.measure(X, np.random.default_rng(0))
    assert y.mean() == pytest.approx(3.5, abs=0.01)
    assert y.std() == pytest.approx(0.2, rel=0.03)
    np.testing.assert_array_equal(objective.true_speed(X[:2]), [3.5, 3.5])


def test_grid_optimum_finds_the_maximum_to_the_refined_step() -> None:
    found = grid_optimum(GaitObjective(_speed, 2), step_deg=20.0, refine=2)
    err = np.abs((found.phases_deg - [200.0, 33.0] + 180) % 360 - 180)
    assert np.all(err <= 20.0 / 8 + 1e-9)
    assert found.speed_cm_min == pytest.approx(3.5, abs=1e-2)
