"""Public simulator entry points and their input checks (ipmcfab/dynamics/simulate.py)."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.dynamics.chain import model_for_robot
from ipmcfab.dynamics.simulate import simulate, simulate_speeds
from ipmcfab.errors import SpecError


def test_trajectory_speed_is_its_own_mean_displacement() -> None:
    model = model_for_robot("LBLBL")
    traj = simulate(model, [0, 30, 270, 0, 110], duration_s=40.0)
    assert traj.position_m.shape == (traj.time_s.size, 3)
    assert traj.charge_c.shape == (traj.time_s.size, 5)
    assert traj.node_names == ("node 1 (leg 1)", "node 2 (leg 2)", "node 3 (leg 3)")
    assert abs(traj.speed_cm_min - traj.position_m[-1].mean() / 40.0 * 6000.0) < 1e-6
    np.testing.assert_allclose(
        traj.speed_cm_min, simulate_speeds(model, [[0, 30, 270, 0, 110]], duration_s=40.0)
    )


def test_shifting_every_phase_by_a_period_changes_nothing() -> None:
    model = model_for_robot("LBBL")
    gait = np.array([[10.0, 50.0, 200.0, 300.0]])
    np.testing.assert_allclose(
        simulate_speeds(model, gait), simulate_speeds(model, gait + 360.0), rtol=1e-9
    )


@pytest.mark.parametrize(
    ("phases", "amplitude", "kwargs", "fragment"),
    [
        ([[0, 0, 270]], 3.0, {}, "needs 4 phases"),
        ([[0, 0, 270, np.nan]], 3.0, {}, "finite"),
        ([[0, 0, 270, 90]], 0.0, {}, "positive"),
        ([[0, 0, 270, 90]], [3.0, 3.0], {}, "amplitude_v"),
        ([[0, 0, 270, 90]], 3.0, {"frequency_hz": -1.0}, "frequency_hz"),
        ([[0, 0, 270, 90]], 3.0, {"duration_s": 0.0}, "duration_s"),
    ],
)
def test_bad_gaits_are_refused(
    phases: list[list[float]], amplitude: object, kwargs: dict[str, float], fragment: str
) -> None:
    model = model_for_robot("LBBL")
    with pytest.raises(SpecError, match=fragment):
        simulate_speeds(model, phases, amplitude, **kwargs)  # type: ignore[arg-type]
