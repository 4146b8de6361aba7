"""The full-order reference simulator (ipmcfab/dynamics/reference.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from ipmcfab.dynamics.chain import model_for_robot
from ipmcfab.dynamics.reference import reference_rhs, simulate_reference
from ipmcfab.dynamics.statespace import eq6_matrices


@pytest.mark.parametrize(
    ("mu", "momentum_sd", "seed"),
    [
        (None, 1e-6, 0),  # the default friction coefficient
        # momenta ~ m v with v ~ 1 cm/s: the legs' viscous forces exceed mu N, tanh saturates
        (1e-3, 1e-5, 1),
    ],
)
def test_jacobian_matches_finite_differences(
    mu: float | None, momentum_sd: float, seed: int
) -> None:
    model = model_for_robot("LBLBL")
    if mu is not None:
        model = model.with_friction_coefficient(mu)
    rhs = reference_rhs(model, np.array([0, 30, 270, 0, 110.0]), 3.0, 0.05)
    rng = np.random.default_rng(seed)
    n = model.n_nodes
    y = np.concatenate(
        [
            rng.normal(0, momentum_sd, n),
            rng.normal(0, 1e-3, n),
            rng.normal(0, 0.02, model.n_actuators),
        ]
    )
    jac = rhs.jacobian(3.0, y)
    scale = np.abs(y) * 1e-6 + 1e-12
    numeric = np.empty_like(jac)
    for j in range(y.size):
        step = np.zeros_like(y)
        step[j] = scale[j]
        numeric[:, j] = (rhs(3.0, y + step) - rhs(3.0, y - step)) / (2 * scale[j])
    np.testing.assert_allclose(jac, numeric, rtol=1e-5, atol=1e-6 * np.abs(jac).max())


def test_matches_the_exact_solution_when_friction_is_constant() -> None:
    """With c_open_frac = 1 the legs never switch and the model is linear time-invariant:
    its exact solution is one matrix exponential of the system augmented with the drive. That
    holds in the viscous limit (no Coulomb bound, friction_coefficient = inf)."""
    model = model_for_robot("LBBL").replace(c_open_frac=1.0, friction_coefficient=np.inf)
    phases = np.deg2rad([0.0, 40.0, 270.0, 90.0])
    amp, f, duration = 3.0, 0.05, 60.0
    n, n_b, n_a = model.n_nodes, model.n_bodies, model.n_actuators
    w = 2 * np.pi * f
    eq6 = eq6_matrices(
        model.node_mass_kg,
        model.damping_n_s_per_m,
        model.stiffness_n_per_m,
        model.node_friction_n_s_per_m,
    )
    size = 2 * n + n_a + 2  # p, x, q, sin(wt), cos(wt)
    a = np.zeros((size, size))
    a[: 2 * n, : 2 * n] = eq6.system_matrix()
    a[:n, 2 * n : 2 * n + n_b] = eq6.b1 * model.alpha_n_per_c
    qi = 2 * n + np.arange(n_a)
    si, ci = size - 2, size - 1
    a[qi, qi] = -1 / model.time_constant_s
    a[qi, si] = amp * np.cos(phases) / model.resistance_ohm
    a[qi, ci] = amp * np.sin(phases) / model.resistance_ohm
    a[si, ci], a[ci, si] = w, -w
    y0 = np.zeros(size)
    y0[ci] = 1.0
    exact = expm(a * duration) @ y0
    result = simulate_reference(model, np.rad2deg(phases), amp, f, duration, rtol=1e-9)
    stroke = np.abs(result.position_m).max()
    np.testing.assert_allclose(result.position_m[-1], exact[n : 2 * n], atol=1e-6 * stroke)
    np.testing.assert_allclose(result.charge_c[-1], exact[qi], rtol=1e-6)


def test_speed_is_mean_node_displacement_over_duration() -> None:
    model = model_for_robot("LBBL")
    result = simulate_reference(model, np.array([0, 0, 270, 90.0]), duration_s=20.0, rtol=1e-7)
    expected = result.position_m[-1].mean() / 20.0 * 6000.0
    assert abs(result.time_s[-1] - 20.0) < 1e-12
    assert abs(result.speed_cm_min - expected) < 1e-12
