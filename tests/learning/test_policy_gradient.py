"""Kohl and Stone's policy gradient against an independent implementation of one step."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.policy_gradient import PolicyGradient

BOUNDS = [(-1000.0, 1000.0)] * 3


def _reference_step(
    theta: np.ndarray, xs: np.ndarray, ys: np.ndarray, eps: float, eta: float
) -> np.ndarray:
    """Kohl and Stone 2004, Fig. 2, written out with loops."""
    signs = np.rint((xs - theta) / eps)
    adjust = np.zeros(len(theta))
    for j in range(len(theta)):
        groups = {
            s: [y for y, sj in zip(ys, signs[:, j], strict=True) if sj == s] for s in (1, 0, -1)
        }
        if not groups[1] or not groups[-1]:
            continue
        plus, minus = np.mean(groups[1]), np.mean(groups[-1])
        if groups[0] and np.mean(groups[0]) > max(plus, minus):
            continue
        adjust[j] = plus - minus
    norm = np.linalg.norm(adjust)
    return theta + (eta * adjust / norm if norm > 0 else 0.0)


def test_one_step_matches_the_reference_algorithm() -> None:
    def f(X: np.ndarray) -> float:
        return float(-np.sum((X - np.array([50.0, -30.0, 10.0])) ** 2 * np.array([1.0, 2.0, 0.5])))

    pg = PolicyGradient(
        BOUNDS, [False] * 3, [0.0, 0.0, 0.0], epsilon=5.0, eta=7.0, n_perturbations=12, seed=3
    )
    for _ in range(3):
        theta = pg.recommend()
        xs = np.array([pg.ask() for _ in range(12)])
        ys = np.array([f(x) for x in xs])
        for x, y in zip(xs, ys, strict=True):
            pg.tell(x, y)
        np.testing.assert_allclose(pg.recommend(), _reference_step(theta, xs, ys, 5.0, 7.0))
    assert pg.n_steps == 3


def test_no_step_when_staying_put_scores_best() -> None:
    pg = PolicyGradient(
        [(-100.0, 100.0)], [False], [0.0], epsilon=1.0, eta=5.0, n_perturbations=30, seed=0
    )
    for _ in range(30):
        x = pg.ask()
        pg.tell(x, -float(x[0] ** 2))
    assert pg.recommend()[0] == 0.0


def test_linear_objective_moves_eta_uphill_and_phases_wrap() -> None:
    pg = PolicyGradient(
        [(0.0, 360.0)], [True], [350.0], epsilon=10.0, eta=20.0, n_perturbations=8, seed=1
    )
    for _ in range(8):
        x = pg.ask()
        # Increasing in the unwrapped direction of travel around 350 deg.
        pg.tell(x, float(np.sin(np.radians(x[0] - 350.0))))
    assert pg.recommend()[0] == pytest.approx(10.0)  # 350 + 20, wrapped


def test_protocol_errors() -> None:
    pg = PolicyGradient(BOUNDS, [False] * 3, [0.0] * 3, n_perturbations=2)
    with pytest.raises(OptimizerError, match="follow an ask"):
        pg.tell([0.0, 0.0, 0.0], 1.0)
    pg.ask()
    pg.ask()
    with pytest.raises(OptimizerError, match="before asking more"):
        pg.ask()
    with pytest.raises(OptimizerError, match="NaN"):
        pg.tell([0.0, 0.0, 0.0], float("nan"))
    with pytest.raises(OptimizerError, match="epsilon"):
        PolicyGradient(BOUNDS, None, [0.0] * 3, epsilon=0.0)
