"""Property: any prism -- a slab or a tube, any layer height, any loop count -- is laid full.

Coarse parts (a few mm tall) keep the examples quick; the full presets are in test_pipeline.
Slabs start at 3 mm across: a sharp convex corner leaves (1 - pi/4) (w/2)^2 = 0.011 mm^2
bare under the round end of the loop's bead, 4 % of a 1 mm square but 0.5 % of a 3 mm one.
"""

from __future__ import annotations

import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from ipmcfab.slicer import SliceSettings, analyze_gcode, compare_footprint, parse_moves, slice_part
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

MATERIAL = load_material("xr-resin")
PRINTER = load_printer("ipmc-printer")


@st.composite
def prisms(draw: st.DrawFn) -> trimesh.Trimesh:
    height = draw(st.floats(0.6, 2.0))
    if draw(st.booleans()):
        return trimesh.creation.box(
            [draw(st.floats(3.0, 15.0)), draw(st.floats(3.0, 15.0)), height]
        )
    inner = draw(st.floats(1.0, 6.0))
    wall = draw(st.floats(0.5, 3.0))
    tube = trimesh.creation.annulus(r_min=inner, r_max=inner + wall, height=height, sections=96)
    tube.metadata["dims"] = (inner, wall, height)
    return tube


@pytest.mark.slow
@settings(max_examples=25)
@given(prisms(), st.sampled_from([0.1, 0.15, 0.2, 0.3]), st.sampled_from([1, 2, 3]))
def test_any_prism_is_covered_without_overflow(
    mesh: trimesh.Trimesh, layer: float, loops: int
) -> None:
    result = slice_part(
        mesh, MATERIAL, PRINTER, SliceSettings(layer_height_mm=layer, perimeters=loops)
    )
    report = compare_footprint(
        parse_moves(result.gcode)[0], result.mesh, PRINTER.filament_diameter_mm
    )
    assert report.coverage >= 0.99, (mesh.metadata, report.coverage, report.overflow)
    assert report.overflow <= 0.02, report
    info = analyze_gcode(result.gcode)
    assert info.max_volumetric_flow_mm3_s <= MATERIAL.printing.max_volumetric_flow_mm3_s
