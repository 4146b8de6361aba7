"""The legs' Coulomb bound with normal load (chain.py, electrical.py): issue 18."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.dynamics.chain import GRAVITY_M_S2, leg_weight_shares, model_for_robot
from ipmcfab.dynamics.electrical import (
    friction_bound,
    leg_friction,
    leg_friction_force,
    saturation,
)
from ipmcfab.dynamics.fast import fast_speeds
from ipmcfab.dynamics.reference import simulate_reference


def test_lever_rule_shares_the_weight_between_the_legs() -> None:
    masses = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    # Legs on nodes 1 and 3: node 0 overhangs onto leg 1, node 4 onto leg 2, node 2 halves.
    np.testing.assert_allclose(leg_weight_shares(masses, (1, 3)), [1 + 2 + 1.5, 1.5 + 4 + 5])
    # Legs on 0 and 3: node 1 is 1/3 of the way, so 2/3 of it goes to leg 1.
    np.testing.assert_allclose(
        leg_weight_shares(masses, (0, 3)), [1 + 2 * 2 / 3 + 3 / 3, 2 / 3 + 3 * 2 / 3 + 4 + 5]
    )
    model = model_for_robot("LBLBL")
    assert model.leg_weight_n is not None
    assert abs(model.leg_weight_n.sum() - model.total_mass_kg * GRAVITY_M_S2) < 1e-15


def test_saturation_is_the_secant_of_tanh() -> None:
    x = np.array([0.0, 1e-6, 5e-5, 0.3, 2.0, 40.0])
    bound = 2.0
    expected = np.where(x == 0, 1.0, np.tanh(x) / np.where(x == 0, 1.0, x))
    np.testing.assert_allclose(saturation(x * bound, bound), expected, rtol=1e-14)
    assert np.all(saturation(np.array([1.0, -1.0]), np.inf) == 1.0)


def test_friction_force_is_viscous_far_inside_its_bound_and_bounded_beyond() -> None:
    model = model_for_robot("LBBL")
    q = np.array([-0.05, 0.05])  # leg 1 closed, leg 2 open
    amp = np.array([3.0, 3.0])
    c = leg_friction(model, q, amp)
    bound = friction_bound(model, q, amp)
    slow = leg_friction_force(model, q, np.array([1e-6, 1e-6]), amp)
    np.testing.assert_allclose(slow, -c * 1e-6, rtol=1e-9)
    fast = leg_friction_force(model, q, np.array([1e3, -1e3]), amp)
    np.testing.assert_allclose(np.abs(fast), bound, rtol=1e-9)
    assert bound[0] > bound[1]  # the closed gripper adds its grip to its weight
    viscous = model.with_friction_coefficient(np.inf)
    np.testing.assert_allclose(leg_friction_force(viscous, q, np.array([1e3, 1e3]), amp), -c * 1e3)


@pytest.mark.parametrize("mu", [1e-3, 3e-5])
def test_fast_simulator_follows_the_reference_when_the_bound_bites(mu: float) -> None:
    """Low friction coefficients put the legs' bound near their viscous forces (the default
    mu = 0.3 leaves it ~1e4 times above): the secant iteration must track Radau."""
    model = model_for_robot("LBBL").with_friction_coefficient(mu)
    gait = np.array([0.0, 0.0, 270.0, 90.0])
    fast = fast_speeds(model, gait, np.full(4, 3.0), 0.05, 60.0)[0]
    reference = simulate_reference(model, gait, rtol=1e-7).speed_cm_min
    viscous = simulate_reference(model.with_friction_coefficient(np.inf), gait, rtol=1e-7)
    assert abs(fast - reference) < 1e-4 * abs(reference)
    # and the bound changes the answer: it is not the viscous model any more
    assert abs(reference - viscous.speed_cm_min) > 10 * abs(fast - reference)
