"""The quasi-static Coulomb balance (ipmcfab/dynamics/grip.py), against forces worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ipmcfab.dynamics.calibration import CALIBRATED_ALPHA
from ipmcfab.dynamics.chain import FRICTION_COEFFICIENT, GRAVITY_M_S2, model_for_robot
from ipmcfab.dynamics.drive import Drive
from ipmcfab.dynamics.grip import grip_check


def _charge_amplitude(r_ohm: float, c_f: float, volts: float, hz: float = 0.05) -> float:
    return c_f * volts / math.sqrt(1 + (2 * math.pi * hz * r_ohm * c_f) ** 2)


def test_lbbl_forces_from_table1_by_hand() -> None:
    check = grip_check(model_for_robot("LBBL"))
    # Table 1: body one R 140 ohm, C 16 mF; body two 260 ohm, 24 mF; legs one and three.
    body = [
        CALIBRATED_ALPHA * _charge_amplitude(r, c, 3.0) for r, c in ((140, 16e-3), (260, 24e-3))
    ]
    np.testing.assert_allclose(check.body_force_n, body, rtol=1e-12)
    # LBBL's weight: m1 of body one (1.4 g) on node 0, m2 + m2 (1.0 + 0.7 g) on node 1, split
    # half to each leg, m1 of body two (1.2 g) on node 2.
    weights = np.array([1.4 + 0.85, 1.2 + 0.85]) * 1e-3 * GRAVITY_M_S2
    np.testing.assert_allclose(check.leg_weight_n, weights, rtol=1e-12)
    mu = FRICTION_COEFFICIENT
    np.testing.assert_allclose(check.open_drag_n, mu * weights, rtol=1e-12)
    grips = [
        CALIBRATED_ALPHA * _charge_amplitude(r, c, 3.0) for r, c in ((100, 55e-3), (210, 52e-3))
    ]
    np.testing.assert_allclose(check.closed_hold_n, mu * (weights + grips), rtol=1e-12)
    assert check.verdict == "crawls"
    assert "crawls" in check.message and "\n" not in check.message


def test_a_weak_drive_stalls_just_below_the_open_legs_drag() -> None:
    """The bodies' force is linear in the amplitude: the stall threshold is where the strongest
    body's force meets the lighter leg's drag."""
    model = model_for_robot("LBBL")
    at_1v = grip_check(model, Drive(amplitude_v=1.0))
    threshold = float(at_1v.open_drag_n.min() / at_1v.body_force_n.max())  # in volts
    assert 0.01 < threshold < 0.1
    below = grip_check(model, Drive(amplitude_v=0.98 * threshold))
    above = grip_check(model, Drive(amplitude_v=1.02 * threshold))
    assert below.verdict == "stalls" and above.verdict == "crawls"
    assert below.message.startswith("grip: it will stall:")


def test_a_grip_weaker_than_the_middle_legs_weight_slips() -> None:
    """LBLBL's middle node carries two bodies' m2: without grip force, no single closed leg
    holds the other two's drag (each leg carries its own node: w_mid > w_end)."""
    model = model_for_robot("LBLBL")
    assert model.leg_weight_n is not None
    no_grip = model.replace(grip_force_n=np.zeros(3))
    check = grip_check(no_grip)
    assert check.verdict == "slips"
    mu, w = FRICTION_COEFFICIENT, model.leg_weight_n
    assert check.hold_margin_n == pytest.approx(mu * (2 * w.max() - w.sum()))
    assert check.message.startswith("grip: it will slip:")
    # a grip force just above the missing weight holds again
    needed = w.sum() - 2 * w.max()
    enough = model.replace(grip_force_n=np.full(3, 1.01 * needed))
    assert grip_check(enough).verdict == "crawls"


def test_the_literature_coupling_stalls_the_estimated_robot() -> None:
    """The estimate with the material's own (literature) coupling: alpha ~0.1 N/C gives the
    bodies a few mN, below the open gripper's drag under its weight share."""
    from ipmcfab.dynamics.chain import chain_model
    from ipmcfab.dynamics.robot import robot_spec
    from ipmcfab.estimate.robot import estimate_robot

    spec, path = robot_spec("crawler-lbbl")
    estimate = estimate_robot(spec, path)
    alpha = estimate.body.alpha_n_per_c
    assert alpha is not None and alpha < 0.5
    check = grip_check(chain_model(estimate.parameters, alpha))
    assert check.verdict == "stalls"
    assert check.body_force_n.max() < check.open_drag_n.min()


@pytest.mark.parametrize("chain", ["B", "LB", "BLB"])
def test_fewer_than_two_legs_always_slip(chain: str) -> None:
    """Nothing holds the robot while its only leg is open (or it has none)."""
    from ipmcfab.dynamics import simulate_speeds

    model = model_for_robot(chain)
    check = grip_check(model)
    assert check.verdict == "slips" and check.message.startswith("grip: it will slip:")
    # the simulators still run such a chain (a legless one once failed in the fast one)
    assert np.isfinite(simulate_speeds(model, np.zeros(model.n_actuators))).all()
