"""Firmware dialects: one table, and what each changes in a program."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.slicer.dialects import DIALECTS, dialect
from ipmcfab.slicer.paths import ExtrusionPath, LayerPaths
from ipmcfab.slicer.program import write_program
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer


def _program(flavor: str) -> str:
    path = ExtrusionPath(np.array([[90.0, 90.0], [110.0, 90.0]]), np.array([0.45]), "solid_infill")
    layer = LayerPaths(0, 0.2, 0.2, (path,), (np.array([[5.0, 45.0], [90.0, 90.0]]),), (True,))
    settings = SliceSettings(layer_height_mm=0.2, flavor=flavor)  # type: ignore[arg-type]
    return write_program(
        [layer], "bar", load_material("xr-resin"), load_printer("ipmc-printer"), settings
    ).gcode


@pytest.mark.parametrize("flavor", sorted(DIALECTS))
def test_each_flavor_ends_its_own_way_and_states_its_limits(flavor: str) -> None:
    text = _program(flavor)
    d = dialect(flavor)
    tail = text.splitlines()[-(len(d.heaters_off) + 2) :]
    assert [t.split(" ;")[0] for t in tail] == [*d.heaters_off, d.fan_off, d.motors_off]
    assert d.firmware in text.splitlines()[1]
    assert "315" in text.splitlines()[2] and "210" in text.splitlines()[2]


def test_one_layer_program_is_exact() -> None:
    body = _program("marlin").split(";TYPE:prime\n")[1].splitlines()
    assert body[:11] == [
        "G0 Z0.200 F300.000",
        "G0 X5.000 Y5.000 F3600.000",
        # 40 mm of bead 0.2 x (0.45 - 0.2 (1 - pi/4)) mm^2 over 1.75 mm filament, at 5 mm/s
        "G1 X5.000 Y45.000 E1.35395 F300.000",
        ";LAYER:0",
        ";Z:0.2000 HEIGHT:0.2000",
        "G0 Z0.600",  # lifted travel: 0.4 mm hop
        "G0 X90.000 Y90.000 F3600.000",
        "G0 Z0.200 F300.000",
        ";TYPE:solid_infill",
        # 20 mm more (rounded totals differ by this), at the first-layer F300 already set
        "G1 X110.000 Y90.000 E0.67698",
        ";TYPE:end",
    ]


def test_unknown_flavor() -> None:
    with pytest.raises(ValueError, match="known flavors"):
        dialect("sailfish")
