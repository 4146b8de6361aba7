"""Acquisition functions against their closed forms on a model with known posterior."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import (
    BestObserved,
    ExpectedImprovement,
    KnownTarget,
    ProbabilityOfImprovement,
    ShrinkingTarget,
    UpperConfidenceBound,
)


class _Known:
    """mean = x0, std = 1 + x1 (an analytic posterior)."""

    def predict(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return X[:, 0].copy(), 1.0 + X[:, 1]


X = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.5], [-1.0, 3.0]])


def test_pi_is_eq12_negated_and_orders_like_pi() -> None:
    pi = ProbabilityOfImprovement(_Known(), target=1.5)
    z = pi(X)
    np.testing.assert_allclose(z, -(1.5 - X[:, 0]) / (1 + X[:, 1]))
    np.testing.assert_allclose(pi.probability(X), norm.sf((1.5 - X[:, 0]) / (1 + X[:, 1])))
    assert np.argmax(z) == np.argmax(pi.probability(X))


def test_ei_matches_monte_carlo() -> None:
    ei = ExpectedImprovement(_Known(), target=0.7)(X)
    rng = np.random.default_rng(0)
    draws = X[:, 0] + (1 + X[:, 1]) * rng.standard_normal((400_000, len(X)))
    np.testing.assert_allclose(ei, np.maximum(draws - 0.7, 0).mean(axis=0), rtol=0.01)


def test_ucb() -> None:
    np.testing.assert_allclose(
        UpperConfidenceBound(_Known(), beta=9.0)(X), X[:, 0] + 3 * (1 + X[:, 1])
    )


def test_target_rules() -> None:
    y = np.array([1.0, 3.0, 2.0])
    assert BestObserved()(y) == 3.0
    assert KnownTarget(5.0)(y) == 5.0
    assert ShrinkingTarget(0.5, 0.5)(y) == pytest.approx(3.0 + 0.5 * 2.0 * 0.125)
    longer = np.append(y, [0.0] * 5)
    assert ShrinkingTarget(0.5, 0.5)(longer) < ShrinkingTarget(0.5, 0.5)(np.append(y, 0.0))
    with pytest.raises(OptimizerError):
        ShrinkingTarget(0.5, 1.5)
    with pytest.raises(OptimizerError):
        KnownTarget(float("nan"))
