"""The writer's exact output, and E that never drifts from the requested filament."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.slicer.writer import GcodeWriter


def test_relative_extrusion_lines_are_exact() -> None:
    w = GcodeWriter(relative_e=True)
    w.extrusion_mode()
    w.move_z(0.2, 5)
    w.move_z(0.2, 5)  # already there: nothing written
    w.travel(10, 20.5, 60)
    w.extrude([[11, 20.5], [12.25, 21]], [0.123456, 0.1], [10, 10])
    w.extrude([[13, 21]], [0.05], [8])
    w.retract(0.5, 20)
    assert w.text().splitlines() == [
        "M83 ; relative E",
        "G92 E0",
        "G0 Z0.200 F300.000",
        "G0 X10.000 Y20.500 F3600.000",
        "G1 X11.000 Y20.500 E0.12346 F600.000",
        "G1 X12.250 Y21.000 E0.10000",
        "G1 X13.000 Y21.000 E0.05000 F480.000",
        "G1 E-0.50000 F1200.000",
    ]


def test_absolute_extrusion_writes_running_totals() -> None:
    w = GcodeWriter(relative_e=False)
    w.extrusion_mode()
    w.extrude([[1, 0], [2, 0]], [0.333333, 0.333333], [5, 5])
    w.reset_e()
    w.extrude([[3, 0]], [0.1], [5])
    assert w.text().splitlines() == [
        "M82 ; absolute E",
        "G92 E0",
        "G1 X1.000 Y0.000 E0.33333 F300.000",
        "G1 X2.000 Y0.000 E0.66667",
        "G92 E0",
        "G1 X3.000 Y0.000 E0.10000",
    ]


@given(st.lists(st.floats(1e-6, 0.01), min_size=1, max_size=300))
def test_relative_e_sums_to_rounded_total(steps: list[float]) -> None:
    w = GcodeWriter(relative_e=True)
    xy = np.zeros((len(steps), 2))
    for i in range(0, len(steps), 7):  # several calls, as a layer's paths are written
        w.extrude(xy[i : i + 7], steps[i : i + 7], 10)
    written = sum(float(line.split("E")[1].split()[0]) for line in w.text().splitlines())
    # Each step is the difference of rounded totals, so the file's sum is the rounded total:
    # no drift however many steps, unlike rounding each step on its own.
    assert abs(written - round(sum(steps), 5)) < 1e-9 * len(steps) + 1e-9
    assert abs(w.filament_mm - sum(steps)) <= 5e-6 + 1e-12
