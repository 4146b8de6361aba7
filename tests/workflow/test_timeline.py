"""The timeline: prints back to back, then the protocol's steps grouped by stage and cycle."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from ipmcfab.process.steps import Step, number_steps
from ipmcfab.workflow.timeline import PRINT_HANDS_ON_MIN, PRINT_SETUP_MIN, build_timeline, wet_rows


def _step(title: str, stage: str, minutes: float, hands_on: float, temp: float | None) -> Step:
    return Step(title, stage, minutes, hands_on, temp, (), "")


def _protocol() -> Any:
    steps = [
        _step("Make up and heat the hydrolysis bath", "hydrolysis", 30, 30, 75),
        _step("Hydrolyse (functionalize)", "hydrolysis", 470.8, 5, 75),
        _step("Rinse 1 of 1 in deionized water", "hydrolysis", 30, 5, 75),
        _step("Acid exchange in 20 wt% nitric acid", "plating", 120, 15, 25),
        _step("Rinse in deionized water", "plating", 30, 5, 25),
    ]
    for c in (1, 2):
        steps += [
            _step(f"Cycle {c}/2: platinum salt soak", "plating", 180, 15, 25),
            _step(f"Cycle {c}/2: reduce with NaBH4", "plating", 180, 30, 40),
            _step(f"Cycle {c}/2: rinse in deionized water", "plating", 30, 7, 25),
        ]
    steps.append(_step("Segment the electrodes", "segmentation", 36.3, 36.3, None))
    return SimpleNamespace(steps=number_steps(steps))


def test_wet_steps_group_by_stage_and_cycle() -> None:
    rows = wet_rows(_protocol(), start_min=100.0)
    assert [r.label for r in rows] == [
        "Functionalize (hydrolysis), rinse and check",
        "Acid exchange and rinse",
        "Plating cycle 1/2: Pt salt soak, NaBH4 reduction, rinse",
        "Plating cycle 2/2: Pt salt soak, NaBH4 reduction, rinse",
        "Segment the electrodes",
    ]
    assert [r.duration_min for r in rows] == pytest.approx([530.8, 150, 390, 390, 36.3])
    assert [r.hands_on_min for r in rows] == pytest.approx([40, 20, 52, 52, 36.3])
    assert [r.start_min for r in rows] == pytest.approx([100, 630.8, 780.8, 1170.8, 1560.8])
    assert [r.detail for r in rows] == [
        "protocol steps 1-3 at 75 C",
        "protocol steps 4-5 at 25 C",
        "protocol steps 6-8 at 25, 40 C",
        "protocol steps 9-11 at 25, 40 C",
        "protocol step 12",
    ]


def test_prints_come_first_one_after_another() -> None:
    body = SimpleNamespace(
        name="body",
        copies=2,
        roles=("body 1", "body 2"),
        files={"gcode": "b.gcode"},
        gcode_info=SimpleNamespace(estimated_time_s=600.0, tools=None),
    )
    leg = SimpleNamespace(
        name="leg",
        copies=1,
        roles=("leg 1 (rear)",),
        files={"gcode": "l.gcode"},
        gcode_info=SimpleNamespace(estimated_time_s=120.0, tools=None),
    )
    timeline = build_timeline([body, leg], _protocol())  # type: ignore[list-item]
    prints = [r for r in timeline.rows if r.stage == "print"]
    assert [r.label for r in prints] == [
        "Print body (1 of 2): body 1",
        "Print body (2 of 2): body 2",
        "Print leg: leg 1 (rear)",
    ]
    each = [10 + PRINT_SETUP_MIN, 10 + PRINT_SETUP_MIN, 2 + PRINT_SETUP_MIN]
    assert [r.duration_min for r in prints] == pytest.approx(each)
    assert [r.start_min for r in prints] == pytest.approx([0, each[0], each[0] + each[1]])
    wet = sum(s.duration_min for s in _protocol().steps)
    assert timeline.total_min == pytest.approx(sum(each) + wet)
    assert timeline.stage_min("print") == pytest.approx(sum(each))
    hands_on = 3 * PRINT_HANDS_ON_MIN + sum(s.hands_on_min for s in _protocol().steps)
    assert timeline.hands_on_min == pytest.approx(hands_on)
