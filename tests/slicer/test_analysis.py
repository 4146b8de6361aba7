"""The G-code analyser on hand-written programs whose answers are known."""

from __future__ import annotations

import math

import pytest

from ipmcfab.errors import SliceError
from ipmcfab.slicer.analysis import analyze_gcode, parse_moves

PROGRAM = """; filament_diameter_mm = 1.75
; density_g_cm3 = 2
M140 S200
M190 S200
M104 S295
M109 S300
G90
M83
G92 E0
;TYPE:prime
G0 Z0.2 F600
G1 X0 Y10 E1.0 F600
;TYPE:external_perimeter
G0 X10 Y10 F6000
G1 X20 Y10 E0.5 F300
G1 E-0.8 F1800
G1 E0.8
G0 Z0.4
G1 X10 Y10 E0.5 F600
"""


def test_known_program() -> None:
    info = analyze_gcode(PROGRAM)
    fil = math.pi * 1.75**2 / 4
    assert info.layers == 2
    assert info.filament_mm == pytest.approx(2.0)
    assert info.filament_mm3 == pytest.approx(2.0 * fil)
    assert info.filament_g == pytest.approx(2.0 * fil * 2.0 / 1000)
    assert info.part_mm3 == pytest.approx(1.0 * fil)  # prime line left out
    assert info.max_nozzle_temp_c == 300 and info.max_bed_temp_c == 200
    assert info.retractions == 1
    # fastest melt: the prime line, 1 mm of filament over 10 mm at 10 mm/s -> 1 mm/s of feed
    assert info.max_filament_feed_mm_s == pytest.approx(1.0)
    assert info.max_volumetric_flow_mm3_s == pytest.approx(1.0 * fil)
    times = [0.2 / 10, 10 / 10, 10 / 100, 10 / 5, 0.8 / 30, 0.8 / 30, 0.2 / 30, 10 / 10]
    assert info.estimated_time_s == pytest.approx(sum(times))
    assert info.bbox_min_mm == (0.0, 0.0, 0.2) and info.bbox_max_mm == (20.0, 10.0, 0.4)


def test_absolute_extrusion_and_resets() -> None:
    text = "M82\nG92 E0\nG1 X1 Y0 Z0.1 E0.5 F600\nG1 X2 E1.0\nG92 E0\nG1 X3 E0.25\n"
    moves, _ = parse_moves(text)
    assert list(moves.de) == pytest.approx([0.5, 0.5, 0.25])
    assert analyze_gcode(text, filament_diameter_mm=2.85).filament_diameter_mm == 2.85


def test_relative_positioning() -> None:
    moves, _ = parse_moves("G91\nG1 X1 Y1 Z0.2 E0.1 F60\nG1 X1 E0.1\n")
    assert moves.x1[-1] == 2 and moves.y1[-1] == 1


def test_not_gcode_is_an_error() -> None:
    with pytest.raises(SliceError, match="no G0/G1"):
        analyze_gcode("hello\nworld\n")


def test_numbers_with_exponents_are_read() -> None:
    info = analyze_gcode("M104 S3e2\nM140 S2.0e2\nM83\nG1 X1 Y0 Z0.1 E1e-1 F600\nG1 X2 E+.1\n")
    assert info.max_nozzle_temp_c == 300 and info.max_bed_temp_c == 200
    assert info.filament_mm == pytest.approx(0.2)
    assert info.bbox_max_mm[0] == 2.0
