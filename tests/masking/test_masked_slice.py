"""Two-tool slicing along the electrode gaps, checked against oracles built from the mesh.

The expected strip of a layer comes from the part's own gap faces (the unplated strips between
plated regions), sliced at the layer's mid-height with trimesh (tests/masking/oracle.py). The
deposit is each tool's extrusion lines buffered by half their width; neither comes from the
code under test.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import shapely

from ipmcfab.geometry import load_input
from ipmcfab.process.masking import plan_mask
from ipmcfab.slicer import analyze_gcode, slice_input, slice_part
from ipmcfab.slicer.masked import slice_masked
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

from .oracle import expected_strips, skin_strips, tool_deposit

SMALL = ("height_mm=1", "pocket_height_mm=0.5")
#: The nozzle the mask plans are sized for: the printer the tests slice on (mm).
NOZZLE_MM = load_printer("ipmc-printer").nozzle_diameter_mm
#: sha256 of the G-code of linear-actuator with SMALL, computed with the code of main at
#: 4adbb9d (the slicer's 1 nm section rounding merged, no mask code yet): the single-material
#: path must not change.
MAIN_SHA256 = "80b695c137b7dae9cf17ab21b55c1bf8f8ea0952942bb28feb47921824c03cbb"


@pytest.fixture(scope="module")
def masked():
    part = load_input("linear-actuator", SMALL)
    plan = plan_mask(
        part,
        load_mask_material("fep-mask"),
        load_chemistry_recipe("carrico2019"),
        nozzle_diameter_mm=NOZZLE_MM,
    )
    result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
    single = slice_part(part, load_material("xr-resin"), load_printer("ipmc-printer"))
    return part, result, single


def _bounds(part, result) -> list[tuple[float, float, float, float, float]]:
    """Per layer with a through-wall strip: (strip area, T1 coverage, T1 outside, T0 coverage,
    T0 outside), against the oracle's strips (tests/masking/oracle.py)."""
    plan, rows = result.plan, []
    for layer in result.layers:
        z_part = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        walls, lone = expected_strips(
            part, z_part, result.offset_mm, layer.section, plan.bead_mm, plan.skin_depth_mm
        )
        if walls.area < 1e-6:
            continue
        expected = shapely.union(walls, lone)
        rest = shapely.difference(layer.section, expected)
        t1, t0 = tool_deposit(layer, 1), tool_deposit(layer, 0)
        area = expected.area
        rows.append(
            (
                area,
                shapely.intersection(t1, expected).area / area,
                shapely.difference(t1, expected).area / area,
                shapely.intersection(t0, rest).area / rest.area,
                shapely.difference(t0, rest).area / rest.area,
            )
        )
    return rows


def _assert_issue_bounds(rows) -> None:
    for _, t1_in, t1_out, t0_in, t0_out in rows:
        assert t1_in >= 0.98 and t1_out <= 0.02
        assert t0_in >= 0.99 and t0_out <= 0.02


def test_tools_cover_their_regions_layer_by_layer(masked):
    part, result, _ = masked
    assert result.plan.mode == "through-wall"
    rows = _bounds(part, result)
    assert len(rows) == len(result.layers)
    assert all(area > 0.5 for area, *_ in rows)  # eight strips ~0.8 x 1 mm each
    _assert_issue_bounds(rows)


@pytest.fixture(scope="module")
def gripper():
    part = load_input("gripper")
    plan = plan_mask(
        part,
        load_mask_material("fep-mask"),
        load_chemistry_recipe("carrico2019"),
        nozzle_diameter_mm=NOZZLE_MM,
    )
    return part, slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))


def test_gripper_strips_meet_the_bounds_with_square_corners(gripper):
    # The exterior gap (3.1 mm, over the tab's width) faces a 1.0 mm interior gap: the hull
    # of the two would be a trapezoid with 31 deg corners that no round bead fills (T1
    # covered 0.974 of it); the strip is a T whose sides meet the faces square.
    part, result = gripper
    rows = _bounds(part, result)
    above_tab = [layer for layer in result.layers if layer.top_z_mm - result.offset_mm[2] > 2.2]
    assert len(rows) >= len(above_tab) > 30
    assert all(area > 1.5 for area, *_ in rows)  # 3.1 x 0.5 flange + 1.0 x 0.3 stem
    _assert_issue_bounds(rows)
    assert result.left_out is None  # the trapezoid's corners were left out (2.37 mm^2)


def test_a_lone_gap_over_the_tab_is_a_skin_that_isolates_its_face(gripper):
    # Below the tab's top the interior gap has no gap across: behind it are the wall and the
    # coupling tab, which must stay precursor. A skin keeps Pt off the gap's face to the
    # recipe's depth (Pt penetration + margin), so interior-0 and interior-1 are apart; the
    # tab's own faces are unplated faces the protocol abrades, as in an unmasked part.
    part, result = gripper
    plan = result.plan
    low = [layer for layer in result.layers if layer.top_z_mm - result.offset_mm[2] < 2.0]
    assert low
    for layer in low:
        z_part = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        walls, face = expected_strips(
            part, z_part, result.offset_mm, layer.section, plan.bead_mm, plan.recipe_skin_mm
        )
        assert walls.area == 0 and face.area > 0.09  # the 1.0 mm gap x 0.1 mm
        t1, t0 = tool_deposit(layer, 1), tool_deposit(layer, 0)
        assert shapely.intersection(t1, face).area / face.area >= 0.98
        assert shapely.intersection(t0, face).area / face.area <= 0.02
        core = layer.section.buffer(-(plan.skin_depth_mm + 0.05))
        assert t1.area > 0.1
        assert shapely.intersection(t1, core).area < 0.01 * t1.area
        # along the face, T1 reaches past the gap by no more than its bead's round end
        _, wide = expected_strips(
            part,
            z_part,
            result.offset_mm,
            layer.section,
            plan.bead_mm,
            plan.skin_depth_mm,
        )
        beyond = shapely.difference(t1, wide.buffer(plan.bead_mm / 2, cap_style="flat"))
        assert beyond.area < 1e-3


def test_one_change_per_layer_and_tool_order_alternates(masked):
    _, result, _ = masked
    assert all(c == 1 for c in result.tool_changes)
    firsts = [layer.runs[0].tool for layer in result.layers]
    assert firsts == [i % 2 for i in range(len(firsts))]


def test_gcode_heats_each_tool_before_it_extrudes(masked):
    _, result, _ = masked
    lines = result.gcode.splitlines()
    tool, hot = 0, {0: False, 1: False}
    for line in lines:
        if line.startswith("M109 T"):
            hot[int(line[6])] = True
        elif line.startswith("M104 T"):  # a new target: not at print temperature until M109
            hot[int(line[6])] = False
        elif line.split(" ;")[0] in ("T0", "T1"):
            tool = int(line[1])
        elif line.startswith("G1") and " E" in line and " X" in line:
            assert hot[tool], f"T{tool} extrudes before M109: {line}"


def test_gcode_info_per_tool_matches_the_deposit(masked):
    _, result, single = masked
    info = analyze_gcode(result.gcode)
    assert info.tools is not None and [t.tool for t in info.tools] == [0, 1]
    assert info.tool_changes == len(result.layers)
    assert info.max_tool_changes_per_layer == 1
    t0, t1 = info.tools
    np.testing.assert_allclose(t0.part_mm3, result.extruded_volume_mm3[0], rtol=1e-3)
    np.testing.assert_allclose(t1.part_mm3, result.extruded_volume_mm3[1], rtol=1e-3)
    np.testing.assert_allclose(t1.auxiliary_mm3, result.tower_volume_mm3[1], rtol=1e-3)
    assert t1.max_volumetric_flow_mm3_s <= 0.8 + 1e-6  # the mask's own limit
    assert t0.max_nozzle_temp_c == 300 and t1.max_nozzle_temp_c == 320
    assert t0.standby_temp_c == 240 and t1.standby_temp_c == 280
    # the two tools together lay the single-material part's volume within 2 %
    total = sum(result.extruded_volume_mm3)
    assert abs(total - single.extruded_volume_mm3) / single.extruded_volume_mm3 < 0.02
    assert "tools" not in analyze_gcode(single.gcode).as_dict()


def test_tower_holds_one_purge_per_layer(masked):
    _, result, _ = masked
    m = result.plan.mask.masking
    per_layer = result.tower.area * result.settings.layer_height_mm
    assert per_layer >= max(m.purge_volume_mm3, m.host_purge_volume_mm3) - 1e-9
    assert not result.tower.intersects(shapely.box(*result.solid.bounds[:, :2].ravel()))


def test_without_a_mask_the_gcode_is_unchanged_from_main():
    job = slice_input("linear-actuator", overrides=SMALL)
    assert hashlib.sha256(job.results[0].gcode.encode()).hexdigest() == MAIN_SHA256


def test_skin_mode_is_widened_by_twice_the_front():
    part = load_input("linear-actuator", SMALL)
    recipe = load_chemistry_recipe("carrico2019")
    plan = plan_mask(
        part, load_mask_material("fep-mask"), recipe, "skin", nozzle_diameter_mm=NOZZLE_MM
    )
    # front = rate x (depth / rate + dwell) in the linear model: depth + 1.3 um/min x 240 min
    assert plan.front_mm == pytest.approx(
        plan.gaps[0].strip_width_mm / 2 - plan.gaps[0].gap_width_mm / 2, rel=1e-9
    )
    assert plan.front_mm > 0.312
    # the stated rule, from the recipe and the material: Pt penetration + margin, at least
    # one mask bead (a band thinner than a bead cannot be printed)
    mask = load_mask_material("fep-mask").masking
    rule = max(
        (recipe.plating.pt_penetration_um + mask.skin_margin_um) * 1e-3,
        mask.bead_width_ratio * NOZZLE_MM,
    )
    # on fep-mask one bead is deeper than the recipe's skin
    assert (
        plan.skin_depth_mm
        == pytest.approx(rule)
        == pytest.approx(mask.bead_width_ratio * NOZZLE_MM)
    )


def test_skin_mode_keeps_the_mask_in_the_skin():
    part = load_input("linear-actuator", SMALL)
    recipe = load_chemistry_recipe("carrico2019")
    plan = plan_mask(
        part, load_mask_material("fep-mask"), recipe, "skin", nozzle_diameter_mm=NOZZLE_MM
    )
    result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
    for layer in result.layers[2:-2]:
        t1 = tool_deposit(layer, 1)
        core = layer.section.buffer(-(plan.skin_depth_mm + 0.02))
        assert t1.area > 0
        assert shapely.intersection(t1, core).area < 0.01 * t1.area
        # the strip is as wide as the plan says along the face: the deposit's extent on the
        # outer face near one gap, against the plan's 1 + 2 x front
        assert layer.strip.area > 8 * plan.skin_depth_mm * plan.gaps[0].gap_width_mm


def _skin_bounds(part, result) -> list[tuple[float, float, float, float, float]]:
    """Per layer in skin mode: (z in the part, T1 coverage, T1 outside, T0 coverage, T0
    outside) against the oracle's skins: each gap arc of the mesh widened along its face by the
    plan's front D each side and taken the plan's skin depth under it, square ends (the sizes
    are checked above; the geometry comes from the mesh, not the mask code)."""
    plan, rows = result.plan, []
    for layer in result.layers:
        z_part = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        expected = skin_strips(
            part, z_part, result.offset_mm, layer.section, plan.front_mm, plan.skin_depth_mm
        )
        shortest = min(g.strip_width_mm for g in plan.gaps)
        assert expected.area > 0.9 * shortest * plan.skin_depth_mm
        rest = shapely.difference(layer.section, expected)
        t1, t0 = tool_deposit(layer, 1), tool_deposit(layer, 0)
        rows.append(
            (
                float(z_part),
                shapely.intersection(t1, expected).area / expected.area,
                shapely.difference(t1, expected).area / expected.area,
                shapely.intersection(t0, rest).area / rest.area,
                shapely.difference(t0, rest).area / rest.area,
            )
        )
    return rows


def _skin_slice(name, overrides=()):
    part = load_input(name, overrides)
    recipe = load_chemistry_recipe("carrico2019")
    plan = plan_mask(
        part, load_mask_material("fep-mask"), recipe, "skin", nozzle_diameter_mm=NOZZLE_MM
    )
    return part, slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))


def test_skin_mode_meets_the_issue_bounds_on_the_body():
    part, result = _skin_slice("linear-actuator")
    rows = _skin_bounds(part, result)
    assert len(rows) == len(result.layers) == 60
    _assert_issue_bounds(rows)
    assert result.left_out is None


def test_skin_mode_on_a_short_skin_is_over_by_its_bead_ends():
    # The small actuator (1 mm high, shallower end blocks) needs a shorter front, so its skins
    # are only 1 + 2 D long; a one-bead skin's two gap-fill ends poke 2 x 0.6 r^2 out of it
    # (slicer/gapfill.py), a share 1.2 r^2 / (depth x length) of its area, over 0.02 for a
    # skin shorter than ~3.75 mm. The other bounds hold; T1 stays within that share + 0.005.
    part, result = _skin_slice("linear-actuator", SMALL)
    plan = result.plan
    length = plan.gaps[0].strip_width_mm
    assert length < 3.75
    ends = 1.2 * (plan.bead_mm / 2) ** 2 / (plan.skin_depth_mm * length)
    for _, t1_in, t1_out, t0_in, t0_out in _skin_bounds(part, result):
        assert t1_in >= 0.98 and t0_in >= 0.99 and t0_out <= 0.02
        assert t1_out <= ends + 0.005


def test_skin_mode_on_the_gripper():
    # Above the tab both faces carry a skin (3.72 mm inside, 5.82 mm outside): every bound
    # holds. Below it the only skin is the interior gap's, 3.72 x 0.25 mm, one gap-fill bead
    # whose two round ends each poke 0.6 r^2 out of its square ends (slicer/gapfill.py): that
    # alone is 2 x 0.6 x 0.125^2 = 0.019 mm^2, 2.0 % of the skin, so T1 outside reaches 0.022
    # there (docs/masking.md), over the issue's 0.02; the other bounds hold.
    part, result = _skin_slice("gripper")
    rows = _skin_bounds(part, result)
    above = [r for r in rows if r[0] > 2.2]
    below = [r for r in rows if r[0] < 2.0]
    assert len(above) > 30 and len(below) > 15
    _assert_issue_bounds(above)
    for _, t1_in, t1_out, t0_in, t0_out in below:
        assert t1_in >= 0.98 and t0_in >= 0.99 and t0_out <= 0.02
        assert t1_out <= 0.025
    assert result.left_out is None
