"""The forgetting kernel of time-varying BO (Bogunovic et al. 2016)."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.bayesopt import BayesianOptimizer, default_kernel
from ipmcfab.learning.kernels import Kernel
from ipmcfab.learning.timeaware import ForgettingKernel, time_aware_kernel


def _inputs(index: np.ndarray) -> np.ndarray:
    """Rows of (gait, trial index); the forgetting kernel reads only the last column."""
    return np.column_stack([np.full(index.size, 0.3), index.astype(float)])


def test_closed_form_values() -> None:
    kernel = ForgettingKernel(0.19, learn=False)
    K = kernel(_inputs(np.array([0, 1, 2, 4])), _inputs(np.array([0])))[:, 0]
    # (1 - 0.19)^(d/2) = 0.9^d
    np.testing.assert_allclose(K, [1.0, 0.9, 0.81, 0.6561])
    np.testing.assert_allclose(kernel.diag(_inputs(np.arange(3))), 1.0)


def test_theta_round_trip_and_bounds() -> None:
    kernel = ForgettingKernel(0.05)
    assert kernel.theta.shape == (1,)
    assert kernel.with_theta(kernel.theta).epsilon == pytest.approx(0.05)
    lo, hi = np.exp(kernel.bounds[0])
    # rate = -log(1 - eps) / 2 at the eps bounds
    assert lo == pytest.approx(-0.5 * np.log(1 - 1e-4))
    assert hi == pytest.approx(-0.5 * np.log(0.5))
    fixed = ForgettingKernel(0.05, learn=False)
    assert fixed.theta.shape == (0,) and fixed.bounds.shape == (0, 2)
    assert fixed.gradient(_inputs(np.arange(3))).shape == (3, 3, 0)


def test_analytic_gradient_matches_finite_differences() -> None:
    kernel = ForgettingKernel(0.2)
    A = _inputs(np.array([0, 1, 3, 7]))
    numeric = Kernel.gradient(kernel, A)  # the base class's central differences
    np.testing.assert_allclose(kernel.gradient(A), numeric, rtol=1e-5, atol=1e-9)


def test_positive_definite_on_many_trials() -> None:
    K = ForgettingKernel(0.3, learn=False)(_inputs(np.arange(40)), _inputs(np.arange(40)))
    assert np.linalg.eigvalsh(K).min() > 0


@pytest.mark.parametrize("epsilon", [0.0, 1.0, float("nan")])
def test_bad_epsilon(epsilon: float) -> None:
    with pytest.raises(OptimizerError, match="epsilon"):
        ForgettingKernel(epsilon)


def _tell_degrading(optimizer: BayesianOptimizer) -> None:
    """Gait A (90 deg) starts fast and degrades half-way; gait B (270 deg) stays at 0.5."""
    for i in range(12):
        a_speed = 1.0 if i < 6 else 0.2
        optimizer.tell([90.0], a_speed)
        optimizer.tell([270.0], 0.5)


@pytest.mark.parametrize("epsilon", [None, 0.1], ids=["learned", "fixed"])
def test_time_aware_model_believes_recent_trials(epsilon: float | None) -> None:
    stationary = BayesianOptimizer([(0, 360)], [True], seed=0)
    aware = BayesianOptimizer(
        [(0, 360)], [True], seed=0, kernel=time_aware_kernel(default_kernel([True]), epsilon)
    )
    for optimizer in (stationary, aware):
        _tell_degrading(optimizer)
    gaits = np.array([[90.0], [270.0]])
    mean_stationary, _ = stationary.predict(gaits)
    mean_aware, _ = aware.predict(gaits)
    # Averaged over all trials, A still looks better than B to the stationary GP ...
    assert mean_stationary[0] > mean_stationary[1]
    # ... but A now runs at 0.2, and the time-aware GP knows it.
    assert mean_aware[0] < mean_aware[1]
    assert mean_aware[0] == pytest.approx(0.2, abs=0.1)


def test_wear_prior_lifetime_fraction() -> None:
    """Oracle: the plant's own wear law, stepped by hand."""
    from ipmcfab.dynamics.chain import model_for_robot
    from ipmcfab.dynamics.plant import PlantOptions, RobotPlant
    from ipmcfab.learning.timeaware import WearPrior

    o = PlantOptions()
    prior = WearPrior.from_options(o)
    plant = RobotPlant(model_for_robot("LBBL"), o)
    plant.charge_passed_c = np.full(4, 5.0)
    alpha, cap = plant.degradation_factors()
    assert prior.health(5.0) == pytest.approx(alpha[0] * cap[0])
    alpha_by_hand = o.alpha_floor_frac + (1 - o.alpha_floor_frac) * np.exp(
        -5.0 / o.alpha_charge_scale_c
    )
    cap_by_hand = o.capacitance_floor_frac + (1 - o.capacitance_floor_frac) * np.exp(
        -5.0 / o.capacitance_charge_scale_c
    )
    assert prior.health(5.0) == pytest.approx(alpha_by_hand * cap_by_hand)
    # No wear per trial: health stays, the fraction is 1 whatever the horizon.
    assert prior.lifetime_fraction(5.0, 3.0, 0.0, 30) == pytest.approx(1.0)
    # One trial left: only this one counts.
    assert prior.lifetime_fraction(5.0, 3.0, 0.4, 1) == pytest.approx(1.0)
    by_hand = np.mean([prior.health(5.0 + 0.4 * j) for j in range(10)]) / prior.health(5.0)
    assert prior.lifetime_fraction(5.0, 3.0, 0.4, 10) == pytest.approx(by_hand)
    # Half the amplitude wears (1/2)^(1 + 1) as much per trial, so more of the future is left.
    assert prior.wear_per_trial(1.5, 0.4) == pytest.approx(0.1)
    assert prior.lifetime_fraction(5.0, 1.5, 0.4, 10) > prior.lifetime_fraction(5.0, 3.0, 0.4, 10)
