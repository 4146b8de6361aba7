"""The library side of `ipmcfab estimate`: parts and robots named like on the command line."""

from __future__ import annotations

import pytest

from ipmcfab.errors import SpecError
from ipmcfab.estimate.report import estimate_input


def test_robot_report_holds_its_two_parts_and_the_table() -> None:
    report = estimate_input("crawler-lblbl")
    assert report.kind == "robot"
    assert [p.kind for p in report.parts] == ["linear_actuator", "gripper"]
    estimated = [r for r in report.rows if r.source.startswith("estimate")]
    assert [r.label for r in estimated] == ["body 1", "body 2", "leg 1", "leg 2", "leg 3"]
    assert estimated[0].resistance_ohm == pytest.approx(report.parts[0].resistance_ohm)
    data = report.as_dict()
    assert data["kind"] == "robot" and len(data["rows"]) == len(report.rows)


def test_material_override_changes_the_constants() -> None:
    base = estimate_input("gripper")
    other = estimate_input("gripper", material="aquivion-precursor")
    assert other.parts[0].material == "aquivion-precursor"
    # Aquivion reuses XR resin's constants (nothing measured for it): same numbers.
    assert other.parts[0].capacitance_f == pytest.approx(base.parts[0].capacitance_f)


def test_gripper_alone_has_no_body_figures() -> None:
    (row,) = estimate_input("gripper").rows
    assert row.k_n_per_cm is None and row.b_dyn_s_per_cm is None
    assert row.c_dyn_s_per_cm is not None and row.m1_g is not None


def test_leg_must_be_a_gripper() -> None:
    with pytest.raises(SpecError, match="not a gripper"):
        estimate_input("linear-actuator", leg="linear-actuator")
