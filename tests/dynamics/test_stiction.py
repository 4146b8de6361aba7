"""The reduced model with leg stiction (ipmcfab/dynamics/stiction.py)."""

from __future__ import annotations

import numpy as np

from ipmcfab.dynamics.calibration import PAPER_LBBL_PHASES_DEG
from ipmcfab.dynamics.chain import model_for_robot
from ipmcfab.dynamics.electrical import charge_coefficients
from ipmcfab.dynamics.simulate import simulate_speeds
from ipmcfab.dynamics.stiction import simulate_with_stiction

GAIT = np.array(PAPER_LBBL_PHASES_DEG)
AMP = np.full(4, 3.0)


def test_no_band_is_the_viscous_model() -> None:
    model = model_for_robot("LBBL")
    run = simulate_with_stiction(model, GAIT, AMP, 0.05, 60.0, 0.0, 0.2)
    assert np.all(run.stuck_leg == -1)
    # Leading order in 1/k only (the fast simulator adds the first-order correction).
    assert abs(run.speed_cm_min / simulate_speeds(model, GAIT)[0] - 1) < 2e-3


def test_a_band_no_force_can_break_pins_one_leg_for_good() -> None:
    model = model_for_robot("LBBL")
    run = simulate_with_stiction(model, GAIT, AMP, 0.05, 60.0, 10.0, 1.0)
    assert np.all(run.stuck_leg == run.stuck_leg[0]) and run.stuck_leg[0] >= 0
    node = model.leg_nodes[run.stuck_leg[0]]
    assert np.abs(run.position_m[:, node]).max() < 1e-15
    # With that node pinned the robot only changes shape: at the end every node sits at the
    # sum of the bodies' extensions alpha q(T) / k between it and the pinned node.
    q_end = charge_coefficients(
        np.deg2rad(GAIT), AMP, 0.05, model.resistance_ohm, model.capacitance_f
    ).charge(np.array([60.0]))[0, :2]
    nodes = np.concatenate(
        [[0.0], np.cumsum(model.alpha_n_per_c * q_end / model.stiffness_n_per_m)]
    )
    np.testing.assert_allclose(run.position_m[-1], nodes - nodes[node], atol=1e-12)


def test_moderate_band_lets_legs_rest_for_spans() -> None:
    model = model_for_robot("LBBL")
    run = simulate_with_stiction(model, GAIT, AMP, 0.05, 60.0, 5e-4, 0.2)
    stuck = run.stuck_leg >= 0
    changes = np.count_nonzero(np.diff(stuck.astype(int)))
    assert 0.1 < stuck.mean() < 0.9 and changes >= 4  # sticks and breaks free, repeatedly
    assert run.speed_cm_min != simulate_with_stiction(model, GAIT, AMP, 0.05, 60.0, 0, 0.2)
