"""The realistic plant: stiction, degradation, scatter, noise (ipmcfab/dynamics/plant.py)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from ipmcfab.dynamics.calibration import (
    PAPER_LBBL_PHASES_DEG,
    WEAR_TARGET_RATIO,
    WEAR_TARGET_TRIAL,
)
from ipmcfab.dynamics.chain import model_for_robot
from ipmcfab.dynamics.drive import Drive
from ipmcfab.dynamics.plant import (
    ALPHA_LOG_SD,
    TABLE1_LOG_SD,
    PlantOptions,
    RobotPlant,
    plant_preset,
)
from ipmcfab.dynamics.simulate import simulate_speeds
from ipmcfab.errors import SpecError
from ipmcfab.parameters import load_table1

GAIT = list(PAPER_LBBL_PHASES_DEG)
IDEAL = PlantOptions(
    stiction_band_frac=0.0, degradation=False, scatter_frac=0.0, speed_noise_cm_min=0.0
)


def test_ideal_plant_is_the_model() -> None:
    model = model_for_robot("LBBL")
    plant = RobotPlant(model, IDEAL)
    gaits = np.array([GAIT, [0, 90, 180, 45], [0, 200, 300, 100]], dtype=float)
    plant_speeds = [plant.run(g) for g in gaits]
    np.testing.assert_allclose(plant_speeds, simulate_speeds(model, gaits), rtol=2e-3, atol=1e-3)


def test_nominal_plant_crawls_at_the_measured_speed() -> None:
    """The fitted stiction band turns the model's 2.9 cm/min into the robot's 2.15 (paper,
    Results): a check of the stored fit; the stick-slip pattern below is not fitted."""
    options = PlantOptions(scatter_frac=0.0, speed_noise_cm_min=0.0)
    plant = RobotPlant(model_for_robot("LBBL"), options)
    assert abs(plant.expected_speed(GAIT) - 2.15) < 0.05
    run = plant.run(GAIT)
    assert plant.last_run is not None
    stuck = plant.last_run.stuck_leg
    assert 0.1 < np.mean(stuck >= 0) < 0.9  # legs rest for spans, not always, not never
    # A stuck leg's node does not move (here the rear leg rests, the front one never does).
    leg_nodes = np.array(plant.nominal_model.leg_nodes)
    span = np.flatnonzero(stuck == 0)
    inner = span[np.isin(span + 1, span)]
    moves = np.abs(np.diff(plant.last_run.position_m[:, leg_nodes[0]]))[inner]
    assert inner.size > 100 and moves.max() < 1e-9
    assert abs(run - 2.15) < 0.05


def test_fitted_wear_meets_its_target_and_not_within_eight_runs() -> None:
    """The wear scale is fitted to run 40 / run 1 = 0.5 / 2.15 (calibration.py): that is a
    check of the stored constant, not a validation; not falling below a quarter within 8
    runs and the monotone decline are properties the fit does not impose."""
    options = PlantOptions(scatter_frac=0.0, speed_noise_cm_min=0.0)
    plant = RobotPlant(model_for_robot("LBBL"), options)
    speeds = [plant.run(GAIT) for _ in range(WEAR_TARGET_TRIAL)]
    assert speeds[-1] / speeds[0] == pytest.approx(WEAR_TARGET_RATIO, abs=2e-3)
    assert speeds[7] > 0.5 * speeds[0]
    assert np.all(np.diff(speeds) < 0)  # monotone wear, no cliff
    alpha, cap = plant.degradation_factors()
    assert np.all(alpha < 1) and np.all(cap < 1)
    assert np.all(np.isfinite(plant.charge_passed_c)) and np.all(plant.charge_passed_c > 0)
    plant.reset()
    assert plant.n_runs == 0 and abs(plant.run(GAIT) - speeds[0]) < 1e-9


def test_harsh_preset_falls_below_a_quarter_within_eight_runs() -> None:
    options = plant_preset("harsh", scatter_frac=0.0, speed_noise_cm_min=0.0)
    plant = RobotPlant(model_for_robot("LBBL"), options)
    speeds = [plant.run(GAIT) for _ in range(8)]
    assert speeds[-1] < 0.25 * speeds[0]
    assert plant_preset("previous").alpha_charge_scale_c == 10.0
    with pytest.raises(SpecError, match="harsh") as caught:
        plant_preset("gentle")
    assert caught.value.field == "preset"


def test_wear_charge_grows_with_the_drive_voltage() -> None:
    model = model_for_robot("LBBL")
    plant = RobotPlant(model, IDEAL.model_copy(update={"wear_voltage_exponent": 1.0}))
    plant.run(GAIT, Drive(amplitude_v=1.5))
    assert plant.last_run is not None
    np.testing.assert_allclose(plant.charge_passed_c, 0.5 * plant.last_run.charge_passed_c)
    charge_only = RobotPlant(model, IDEAL.model_copy(update={"wear_voltage_exponent": 0.0}))
    charge_only.run(GAIT, Drive(amplitude_v=1.5))
    np.testing.assert_allclose(charge_only.charge_passed_c, plant.last_run.charge_passed_c)


def _log_sd(values: list[float]) -> float:
    return float(np.std(np.log(values), ddof=1))


def test_table1_scatter_is_the_tables_spread() -> None:
    """TABLE1_LOG_SD against the paper's Table 1 typed in here, and the shipped table file."""
    paper = {  # Carrico et al. 2019, Table 1 (bodies one, two; legs one, two, three)
        ("resistance_ohm", "body"): [140, 260],
        ("resistance_ohm", "leg"): [100, 170, 210],
        ("capacitance_f", "body"): [16, 24],
        ("capacitance_f", "leg"): [55, 56, 52],
        ("stiffness_n_per_m", "body"): [1.30, 0.65],
        ("damping_n_s_per_m", "body"): [59, 63],
        ("node_friction_n_s_per_m", "body"): [56, 57],
        ("node_mass_kg", "end"): [1.4, 1.2],
        ("node_mass_kg", "inner"): [1.0, 0.7],
    }
    assert set(paper) == set(TABLE1_LOG_SD)
    for key, values in paper.items():
        assert TABLE1_LOG_SD[key] == pytest.approx(_log_sd(values), abs=1e-3), key
    table = load_table1()
    bodies = [table["body-one"], table["body-two"]]
    legs = [table["leg-one"], table["leg-two"], table["leg-three"]]
    assert _log_sd([b.electrical.resistance_ohm for b in bodies]) == pytest.approx(
        TABLE1_LOG_SD[("resistance_ohm", "body")], abs=1e-3
    )
    assert _log_sd([g.electrical.capacitance_f for g in legs]) == pytest.approx(
        TABLE1_LOG_SD[("capacitance_f", "leg")], abs=1e-3
    )
    assert _log_sd([b.stiffness_n_per_m for b in bodies]) == pytest.approx(  # type: ignore[union-attr]
        TABLE1_LOG_SD[("stiffness_n_per_m", "body")], abs=1e-3
    )


def test_scattered_robots_spread_like_table1() -> None:
    model = model_for_robot("LBBL")
    options = PlantOptions(speed_noise_cm_min=0.0)
    draws = [RobotPlant(model, options, seed=s).current_model for s in range(400)]
    log_r = np.log([d.resistance_ohm / model.resistance_ohm for d in draws])
    log_k = np.log([d.stiffness_n_per_m / model.stiffness_n_per_m for d in draws])
    log_a = np.log([d.alpha_n_per_c / model.alpha_n_per_c for d in draws])
    np.testing.assert_allclose(
        np.std(log_r[:, :2], axis=0), TABLE1_LOG_SD[("resistance_ohm", "body")], rtol=0.12
    )
    np.testing.assert_allclose(
        np.std(log_r[:, 2:], axis=0), TABLE1_LOG_SD[("resistance_ohm", "leg")], rtol=0.12
    )
    np.testing.assert_allclose(
        np.std(log_k, axis=0), TABLE1_LOG_SD[("stiffness_n_per_m", "body")], rtol=0.12
    )
    np.testing.assert_allclose(np.std(log_a, axis=0), ALPHA_LOG_SD, rtol=0.12)
    uniform = RobotPlant(model, PlantOptions(scatter_frac=0.2), seed=3).current_model
    assert not np.allclose(uniform.capacitance_f, draws[3].capacitance_f)


def test_seeded_scatter_and_noise() -> None:
    model = model_for_robot("LBBL")
    a = [RobotPlant(model, seed=4).run(GAIT) for _ in range(2)]
    b = RobotPlant(model, seed=5).run(GAIT)
    assert a[0] == a[1]
    assert a[0] != b
    plant = RobotPlant(model, seed=4)
    first = [plant.run(GAIT) for _ in range(3)]
    plant.reset()
    assert [plant.run(GAIT) for _ in range(3)] == first
    assert not np.allclose(plant.current_model.resistance_ohm, model.resistance_ohm)


def test_charge_passed_is_the_integral_of_the_current() -> None:
    model = model_for_robot("LBBL")
    plant = RobotPlant(model, IDEAL)
    plant.run(GAIT)
    # Steady |i| averages (2/pi) w C A / sqrt(1 + (w RC)^2) (transient aside: a few per cent).
    w = 2 * np.pi * 0.05
    tau = model.time_constant_s
    mean_abs = 2 / np.pi * w * model.capacitance_f * 3.0 / np.sqrt(1 + (w * tau) ** 2)
    np.testing.assert_allclose(plant.charge_passed_c, mean_abs * 60.0, rtol=0.1)


def test_bad_options_are_refused() -> None:
    with pytest.raises(ValidationError):
        PlantOptions(scatter_frac=-0.1)
    with pytest.raises(ValidationError):
        PlantOptions(stiction_band=1.0)  # type: ignore[call-arg]
