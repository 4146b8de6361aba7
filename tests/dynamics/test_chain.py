"""The chain model's nodes, masses, frictions and validation (ipmcfab/dynamics/chain.py)."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.dynamics.chain import actuator_names, chain_model, model_for_robot, validate_chain
from ipmcfab.errors import SpecError
from ipmcfab.parameters import measured_parameters
from ipmcfab.specs.robot import RobotSpec


def test_lbbl_nodes_from_table1() -> None:
    m = model_for_robot("LBBL", alpha_n_per_c=2.0)
    # Table 1: body one m1 1.4 g m2 1.0 g c 56; body two m1 1.2 g m2 0.7 g c 57 (dyn s/cm).
    np.testing.assert_allclose(m.node_mass_kg, [1.4e-3, 1.7e-3, 1.2e-3])
    np.testing.assert_allclose(m.node_friction_n_s_per_m, [0.056, 0.1 * 0.056, 0.057])
    np.testing.assert_allclose(m.stiffness_n_per_m, [130.0, 65.0])
    np.testing.assert_allclose(m.damping_n_s_per_m, [0.059, 0.063])
    # Actuators: bodies one, two, then legs one and three.
    np.testing.assert_allclose(m.resistance_ohm, [140, 260, 100, 210])
    np.testing.assert_allclose(m.capacitance_f, [16e-3, 24e-3, 55e-3, 52e-3])
    np.testing.assert_allclose(m.grip_capacitance_f, [55e-3, 52e-3])
    assert m.leg_nodes == (0, 2)
    np.testing.assert_allclose(m.alpha_n_per_c, [2.0, 2.0])


def test_lblbl_inner_leg_takes_mean_of_bodies() -> None:
    m = model_for_robot("LBLBL")
    assert m.leg_nodes == (0, 1, 2)
    np.testing.assert_allclose(m.node_friction_n_s_per_m, [0.056, 0.0565, 0.057])
    np.testing.assert_allclose(m.resistance_ohm, [140, 260, 100, 170, 210])


def test_legless_end_node_gets_a_tenth_of_body_one() -> None:
    m = model_for_robot("BLB")
    assert m.leg_nodes == (1,)
    np.testing.assert_allclose(m.node_friction_n_s_per_m, [0.0056, 0.0565, 0.0056])


def test_actuator_names_bodies_then_legs() -> None:
    assert actuator_names("LBBL") == ["body 1", "body 2", "leg 1", "leg 2"]
    assert actuator_names(model_for_robot("LBLBL"))[-1] == "leg 3"


@pytest.mark.parametrize(
    ("chain", "fragment"),
    [("LXBL", "unknown module letter"), ("LLB", "adjacent"), ("LL", "at least one B"), ("", "B")],
)
def test_invalid_chains(chain: str, fragment: str) -> None:
    with pytest.raises(SpecError, match=fragment):
        validate_chain(chain)


def test_non_positive_parameters_are_refused() -> None:
    params = measured_parameters("LBBL")
    with pytest.raises(SpecError, match="alpha"):
        chain_model(params, alpha_n_per_c=0.0)
    m = chain_model(params)
    with pytest.raises(SpecError, match="node_mass_kg"):
        m.replace(node_mass_kg=np.array([1e-3, -1e-3, 1e-3]))
    with pytest.raises(SpecError, match="c_open_frac"):
        m.replace(c_open_frac=0.0)


def test_spec_actuator_choice_is_used() -> None:
    spec = RobotSpec(
        kind="robot",
        name="r",
        chain="LBBL",
        body_actuators=("body-two", "body-one"),
        leg_actuators=("leg-two", "leg-two"),
    )
    m = model_for_robot(spec)
    np.testing.assert_allclose(m.resistance_ohm, [260, 140, 170, 170])
    np.testing.assert_allclose(m.node_mass_kg, [1.2e-3, 1.7e-3, 1.4e-3])


def test_estimate_parameters_come_from_the_estimate_package(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import ipmcfab.estimate.robot as estimate

    calls = []
    measured = measured_parameters("LBBL", leg_names=("leg-two", "leg-two"))

    class FakeEstimate:
        parameters = measured

    def fake_estimate_robot(spec: RobotSpec, path: object, calibration: object) -> object:
        calls.append((spec.name, path))
        assert calibration is None
        return FakeEstimate()

    monkeypatch.setattr(estimate, "estimate_robot", fake_estimate_robot)
    spec = RobotSpec(kind="robot", name="est", chain="LBBL", parameters="estimate")
    m = model_for_robot(spec, "robot.toml")
    assert calls == [("est", "robot.toml")]
    np.testing.assert_allclose(m.resistance_ohm[2:], [170, 170])
