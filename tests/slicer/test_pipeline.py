"""End to end: the G-code's deposit against the mesh, flow limits, temperatures, build volume.

The deposit is rebuilt from the G-code text alone (``ipmcfab.slicer.footprint``): every
extruding segment buffered by half the width its E implies, compared with trimesh's section of
the mesh at mid-layer -- an independent cut from the slicer's manifold3d one.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import trimesh

from ipmcfab.errors import MeshError, PrintabilityError, SliceError
from ipmcfab.geometry import Part, load_input
from ipmcfab.slicer import SliceResult, SliceSettings, analyze_gcode, compare_footprint, parse_moves
from ipmcfab.slicer.flow import ROUNDING
from ipmcfab.slicer.pipeline import slice_part
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

MATERIAL = load_material("xr-resin")
PRINTER = load_printer("ipmc-printer")
WIDTH = 0.45  # default extrusion width for the 0.4 mm nozzle


def _shape(name: str) -> Part | trimesh.Trimesh:
    if name == "sphere-20":
        return trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    if name == "torus":
        return trimesh.creation.torus(
            major_radius=8.0, minor_radius=3.0, major_sections=64, minor_sections=32
        )
    if name == "tube-1.5w":
        return trimesh.creation.annulus(
            r_min=5.0, r_max=5.0 + 1.5 * WIDTH, height=4.0, sections=128
        )
    part = load_input(name)
    assert isinstance(part, Part)
    return part


@functools.cache
def _sliced(name: str, layer_mm: float) -> tuple[SliceResult, object]:
    result = slice_part(_shape(name), MATERIAL, PRINTER, SliceSettings(layer_height_mm=layer_mm))
    moves, _ = parse_moves(result.gcode)
    return result, compare_footprint(moves, result.mesh, PRINTER.filament_diameter_mm)


SHAPES = ["linear-actuator", "gripper", "sphere-20", "torus", "tube-1.5w"]
CASES = [(s, h) for s in SHAPES for h in (0.1, 0.2)]


#: Parts made of walls thinner than two widths, and their thinnest wall (mm). Such a wall is
#: one bead, whose rounded sides cannot fill the section's square edges: a share
#: h (1 - pi/4) / W of its melt is missing unless the bead is widened by that much, and the
#: widening then stands out of the wall's faces. The slicer puts the melt in (a void in a
#: membrane is a leak path), so at 0.2 mm layers these may overflow by up to that share more.
THIN_WALL_MM = {"linear-actuator": 0.8, "gripper": 0.8, "tube-1.5w": 1.5 * WIDTH}


def _overflow_bound(name: str, layer_mm: float) -> float:
    wall = THIN_WALL_MM.get(name)
    if wall is None or layer_mm < 0.2:
        return 0.02
    return 0.02 + layer_mm * ROUNDING / wall


@pytest.mark.slow
@pytest.mark.parametrize(("name", "layer_mm"), CASES)
def test_deposit_covers_the_section_and_stays_inside(name: str, layer_mm: float) -> None:
    result, report = _sliced(name, layer_mm)
    assert report.layers == result.stats.layers
    assert report.coverage >= 0.99, report
    assert report.overflow <= _overflow_bound(name, layer_mm), report
    assert result.left_out is None  # every preset wall is wider than the minimum bead


@pytest.mark.slow
@pytest.mark.parametrize(("name", "layer_mm"), CASES)
def test_extruded_volume_matches_the_mesh(name: str, layer_mm: float) -> None:
    result, report = _sliced(name, layer_mm)
    volume = result.mesh.volume
    assert result.extruded_volume_mm3 / volume == pytest.approx(report.volume_ratio, rel=1e-4)
    assert 0.97 <= report.volume_ratio <= 1.03, report


@pytest.mark.slow
def test_thin_wall_trade_at_two_tenths_follows_the_bead_model() -> None:
    # For a wall W printed as one bead at height h, volume - 1 <= overflow - h (1 - pi/4) / W:
    # melt and footprint cannot both be exact. The default puts the melt in (volume within
    # 3 %, overflow over 2 %); the opposite choice keeps the footprint in and loses the melt.
    wall, h = 1.5 * WIDTH, 0.2
    bound = h * ROUNDING / wall
    keep_footprint = {"thin_wall_full_melt_from_mm": 5.0, "thin_wall_melt_deficit": 1.0}
    for overrides, melt_in in (({}, True), (keep_footprint, False)):
        settings = SliceSettings(layer_height_mm=h, **overrides)  # type: ignore[arg-type]
        result = slice_part(_shape("tube-1.5w"), MATERIAL, PRINTER, settings)
        report = compare_footprint(parse_moves(result.gcode)[0], result.mesh, 1.75)
        assert report.coverage >= 0.99
        assert report.volume_ratio - 1 <= report.overflow - bound + 2e-3, report
        if melt_in:
            assert report.volume_ratio == pytest.approx(1.0, abs=0.03)
            assert 0.02 < report.overflow <= 0.02 + bound
        else:
            assert report.overflow <= 0.02 and report.volume_ratio < 0.97


@pytest.mark.parametrize(
    ("name", "layer_mm"), [("gripper", 0.2), ("sphere-20", 0.2), ("tube-1.5w", 0.1)]
)
def test_flow_temperatures_and_build_volume(name: str, layer_mm: float) -> None:
    result, _ = _sliced(name, layer_mm)
    info = analyze_gcode(result.gcode)
    p = MATERIAL.printing
    assert info.max_volumetric_flow_mm3_s <= p.max_volumetric_flow_mm3_s
    assert info.max_filament_feed_mm_s <= p.max_filament_feed_mm_s
    assert info.max_nozzle_temp_c == p.nozzle_temp_c and info.max_bed_temp_c == p.bed_temp_c
    moves, _ = parse_moves(result.gcode)
    xyz = np.column_stack([moves.x1, moves.y1, moves.z1])
    assert xyz.min() >= 0
    assert np.all(xyz.max(axis=0) <= [PRINTER.build_x_mm, PRINTER.build_y_mm, PRINTER.build_z_mm])
    assert info.retractions == 0  # XR resin: no retraction
    assert info.layers == result.stats.layers


def test_start_sequence_heats_bed_then_nozzle_before_any_move() -> None:
    result, _ = _sliced("gripper", 0.2)
    lines = [ln.split(";")[0].strip() for ln in result.gcode.splitlines()]
    lines = [ln for ln in lines if ln]
    first_move = next(i for i, ln in enumerate(lines) if ln.split()[0] in ("G0", "G1", "G28"))
    head = lines[:first_move]
    assert (
        head.index("M140 S200")
        < head.index("M190 S200")
        < head.index("M104 S300")
        < head.index("M109 S300")
    )
    assert "M107" in head and lines[first_move] == "G28"
    assert "HEATER_0_MAXTEMP >= 315" in result.gcode and "BED_MAXTEMP >= 210" in result.gcode


def test_slow_material_slows_every_extruding_move() -> None:
    slow = load_material("xr-resin", ("printing.max_volumetric_flow_mm3_s=0.2",))
    mesh = trimesh.creation.box([6.0, 4.0, 1.0])
    result = slice_part(mesh, slow, PRINTER, SliceSettings(layer_height_mm=0.2))
    info = analyze_gcode(result.gcode)
    assert 0.18 < info.max_volumetric_flow_mm3_s <= 0.2


def test_retraction_comes_from_the_material() -> None:
    stringy = load_material(
        "xr-resin", ("printing.retract_length_mm=0.8", "printing.retract_speed_mm_s=20")
    )
    mesh = trimesh.creation.box([6.0, 4.0, 1.0])
    mesh2 = mesh.copy()
    mesh2.apply_translation([10, 0, 0])
    result = slice_part(
        trimesh.util.concatenate([mesh, mesh2]),
        stringy,
        PRINTER,
        SliceSettings(layer_height_mm=0.2),
    )
    info = analyze_gcode(result.gcode)
    assert info.retractions >= 5  # at least one per layer between the two islands


def test_bad_inputs_raise_one_line_errors() -> None:
    box = trimesh.creation.box([5.0, 5.0, 2.0])
    open_box = box.copy()
    open_box.update_faces(np.arange(len(open_box.faces)) != 0)
    with pytest.raises(MeshError, match="not watertight"):
        slice_part(open_box, MATERIAL, PRINTER)
    with pytest.raises(PrintabilityError, match="larger than"):
        slice_part(trimesh.creation.box([250.0, 5.0, 2.0]), MATERIAL, PRINTER)
    with pytest.raises(SliceError, match="above 0.8 x"):
        slice_part(box, MATERIAL, PRINTER, SliceSettings(layer_height_mm=0.33))
    hot = load_material("xr-resin", ("printing.nozzle_temp_c=330",))
    with pytest.raises(SliceError, match="max_nozzle_temp_c"):
        slice_part(box, hot, PRINTER)
    hot_bed = load_material("xr-resin", ("printing.bed_temp_c=230",))
    with pytest.raises(SliceError, match="max_bed_temp_c"):
        slice_part(box, hot_bed, PRINTER)


def test_closed_form_box_volume_and_layers() -> None:
    box = trimesh.creation.box([10.0, 6.0, 2.0])
    result = slice_part(box, MATERIAL, PRINTER, SliceSettings(layer_height_mm=0.2))
    assert result.stats.layers == 10
    assert result.extruded_volume_mm3 == pytest.approx(120.0, rel=0.03)
    assert math.isclose(result.offset_mm[2], 1.0)


def test_gcode_does_not_depend_on_the_planning_threads() -> None:
    # a sphere: every layer a new section, so the threads really share the work
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=6.0)
    settings = SliceSettings(layer_height_mm=0.2)
    one = slice_part(sphere, MATERIAL, PRINTER, settings, threads=1)
    two = slice_part(sphere, MATERIAL, PRINTER, settings, threads=2)
    three = slice_part(sphere, MATERIAL, PRINTER, settings, threads=3)
    assert one.gcode == two.gcode == three.gcode


def test_a_prisms_repeated_layers_are_ordered_as_each_would_be_alone() -> None:
    # slice_part orders a layer once per distinct set of island plans and entry point; the
    # oracle orders every layer afresh from where the previous one ended.
    from ipmcfab.slicer.layers import slice_layers
    from ipmcfab.slicer.pipeline import MIN_SEGMENT_MM
    from ipmcfab.slicer.program import prime_line_mm
    from ipmcfab.slicer.regions import layer_regions
    from ipmcfab.slicer.toolpaths import order_layer, plan_islands

    tube = trimesh.creation.annulus(r_min=1.0, r_max=3.2, height=1.5, sections=64)
    settings = SliceSettings(layer_height_mm=0.1)
    result = slice_part(tube, MATERIAL, PRINTER, settings)
    nozzle, width = PRINTER.nozzle_diameter_mm, settings.width_mm(PRINTER.nozzle_diameter_mm)
    layers = slice_layers(result.solid, settings.layer_height_mm, settings.first_layer_mm())
    regions = layer_regions(layers, settings.solid_layers, True)
    beads = (settings.min_bead_mm(nozzle), settings.max_bead_mm(nozzle), nozzle)
    plans = plan_islands(regions, settings, width, beads)
    position = prime_line_mm(settings)[-1]
    assert len(result.layers) == len(regions) == 15
    for reg, plan, got in zip(regions, plans, result.layers, strict=True):
        alone = order_layer(reg, plan, settings, width, position)
        paths = [p.without_short_segments(MIN_SEGMENT_MM) for p in alone.paths]
        assert got.index == reg.index and got.top_z_mm == reg.top_z_mm
        assert len(got.paths) == len(paths) and got.hops == alone.hops
        for a, b in zip(got.paths, paths, strict=True):
            assert a.role == b.role and np.array_equal(a.points, b.points)
            assert np.array_equal(a.widths, b.widths)
        for a, b in zip(got.travels, alone.travels, strict=True):
            assert np.array_equal(a, b)
        position = paths[-1].end
    # and the layers did repeat: layer 5 is layer 3's paths, at its own height
    assert result.layers[5].paths is result.layers[3].paths
