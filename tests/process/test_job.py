"""protocol_job: names to a protocol; the filament length from G-code when given."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import trimesh

from ipmcfab.errors import ProcessError
from ipmcfab.process.job import protocol_job

GCODE = "G90\nM83\nG1 Z0.2 F600\nG1 X0 Y0\nG1 X10 Y0 E1.0 F600\nG1 X10 Y10 E1.0\n"


def test_filament_from_gcode_instead_of_mesh(tmp_path: Path) -> None:
    mesh, gcode = tmp_path / "plate.stl", tmp_path / "plate.gcode"
    trimesh.creation.box((20.0, 10.0, 0.6)).export(mesh)
    gcode.write_text(GCODE)
    by_mesh = protocol_job(str(mesh)).filament
    by_gcode = protocol_job(str(mesh), gcode=str(gcode)).filament
    assert by_mesh is not None and by_gcode is not None
    assert by_mesh.volume_source == "mesh volume" and by_mesh.part_mm3 == pytest.approx(120.0)
    assert by_gcode.volume_source == "G-code"
    assert by_gcode.part_mm3 == pytest.approx(2.0 * math.pi * 1.75**2 / 4)  # 2 mm of filament
    assert by_gcode.length_m == pytest.approx(2.0 * 1.2 / 1000)


def test_drawing_is_refused_before_planning(tmp_path: Path) -> None:
    mesh = tmp_path / "cube.stl"
    trimesh.creation.box((5.0, 5.0, 5.0)).export(mesh)
    with pytest.raises(ProcessError, match="linear actuators"):
        protocol_job(str(mesh), drawing=True)
