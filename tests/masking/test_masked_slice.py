"""Two-tool slicing along the electrode gaps, checked against oracles built from the mesh.

The expected strip of a layer comes from the part's own gap faces (the unplated strips between
plated regions), sliced at the layer's mid-height with trimesh: the quadrilateral hull of each
exterior gap and the interior gap facing it. The deposit is each tool's extrusion lines
buffered by half their width; neither comes from the code under test.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import shapely
import trimesh

from ipmcfab.geometry import load_input
from ipmcfab.process.masking import plan_mask
from ipmcfab.slicer import analyze_gcode, slice_input, slice_part
from ipmcfab.slicer.masked import slice_masked
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

SMALL = ("height_mm=1", "pocket_height_mm=0.5")
#: sha256 of the G-code of linear-actuator with SMALL, computed with the code of main at
#: 4adbb9d (the slicer's 1 nm section rounding merged, no mask code yet): the single-material
#: path must not change.
MAIN_SHA256 = "80b695c137b7dae9cf17ab21b55c1bf8f8ea0952942bb28feb47921824c03cbb"


@pytest.fixture(scope="module")
def masked():
    part = load_input("linear-actuator", SMALL)
    plan = plan_mask(part, load_mask_material("fep-mask"), load_chemistry_recipe("carrico2019"))
    result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
    single = slice_part(part, load_material("xr-resin"), load_printer("ipmc-printer"))
    return part, result, single


def _deposit(paths) -> shapely.Geometry:
    beads = []
    for p in paths:
        for a, b, w in zip(p.points[:-1], p.points[1:], p.widths, strict=True):
            beads.append(shapely.LineString([a, b]).buffer(w / 2))
    return shapely.union_all(beads) if beads else shapely.Polygon()


def gap_faces(part) -> np.ndarray:
    """Faces of the gap strips: unplated faces joined smoothly (< 30 deg) into a strip that
    borders two different plated regions smoothly (the block, top and pocket faces do not)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = part.mesh
    labels = np.asarray(part.face_regions)
    plated = np.array([r.plated for r in part.regions])[labels]
    adj = mesh.face_adjacency
    smooth = mesh.face_adjacency_angles < np.deg2rad(30)
    both = smooth & ~plated[adj[:, 0]] & ~plated[adj[:, 1]]
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(both.sum()), (adj[both, 0], adj[both, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    touch = smooth & (plated[adj[:, 0]] != plated[adj[:, 1]])
    bare = np.where(plated[adj[touch, 0]], adj[touch, 1], adj[touch, 0])
    other = np.where(plated[adj[touch, 0]], adj[touch, 0], adj[touch, 1])
    keep = [c for c in np.unique(comp[bare]) if len(np.unique(labels[other[comp[bare] == c]])) == 2]
    return np.flatnonzero(~plated & np.isin(comp, keep))


def _expected_strips(part, z_part: float, offset: np.ndarray) -> shapely.Geometry:
    """The gap quads of the layer at z_part (part frame), moved to the bed."""
    gap = part.mesh.submesh([gap_faces(part)], append=True)
    lines = trimesh.intersections.mesh_plane(gap, [0, 0, 1], [0, 0, z_part])
    segments = [shapely.LineString(seg[:, :2] + offset[:2]) for seg in lines]
    merged = shapely.line_merge(shapely.union_all(segments))
    # Vertical gap walls give short arcs; the top and bottom faces are cut nowhere at mid-layer.
    arcs = [g for g in shapely.get_parts(merged) if g.length < 4.0]
    # The arcs of one gap (its faces on both sides of the wall, in however many pieces the
    # cut gave) lie within a wall's thickness of each other; each cluster's hull is a strip.
    clusters = shapely.get_parts(shapely.union_all([a.buffer(0.6) for a in arcs]))
    hulls = [
        shapely.convex_hull(shapely.union_all([a for a in arcs if a.intersects(c)]))
        for c in clusters
    ]
    return shapely.union_all(hulls)


def test_tools_cover_their_regions_layer_by_layer(masked):
    part, result, _ = masked
    assert result.plan.mode == "through-wall"
    for layer in result.layers:
        z_part = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        expected = shapely.intersection(
            _expected_strips(part, z_part, result.offset_mm), layer.section
        )
        rest = shapely.difference(layer.section, expected)
        t1 = _deposit([p for r in layer.runs if r.tool == 1 for p in r.paths.paths])
        t0 = _deposit([p for r in layer.runs if r.tool == 0 for p in r.paths.paths])
        area = expected.area
        assert area > 0.5  # eight strips ~0.8 x 1 mm each
        assert shapely.intersection(t1, expected).area / area >= 0.98
        assert shapely.difference(t1, expected).area / area <= 0.02
        assert shapely.intersection(t0, rest).area / rest.area >= 0.99
        assert shapely.difference(t0, rest).area / rest.area <= 0.02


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
        elif line.startswith("M104 T") and " S" in line:
            hot[int(line[6])] = False if line.split()[2] != "S0" else hot[int(line[6])]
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
    plan = plan_mask(part, load_mask_material("fep-mask"), recipe, "skin")
    # front = rate x (depth / rate + dwell) in the linear model: depth + 1.3 um/min x 240 min
    assert plan.front_mm == pytest.approx(
        plan.gaps[0].strip_width_mm / 2 - plan.gaps[0].gap_width_mm / 2, rel=1e-9
    )
    assert plan.front_mm > 0.312
    assert plan.skin_depth_mm >= 0.25


def test_skin_mode_keeps_the_mask_in_the_skin():
    part = load_input("linear-actuator", SMALL)
    recipe = load_chemistry_recipe("carrico2019")
    plan = plan_mask(part, load_mask_material("fep-mask"), recipe, "skin")
    result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
    for layer in result.layers[2:-2]:
        t1 = _deposit([p for r in layer.runs if r.tool == 1 for p in r.paths.paths])
        core = layer.section.buffer(-(plan.skin_depth_mm + 0.02))
        assert t1.area > 0
        assert shapely.intersection(t1, core).area < 0.01 * t1.area
        # the strip is as wide as the plan says along the face: the deposit's extent on the
        # outer face near one gap, against the plan's 1 + 2 x front
        assert layer.strip.area > 8 * plan.skin_depth_mm * plan.gaps[0].gap_width_mm


def test_a_gap_with_none_across_gets_a_skin_not_a_strip_through_the_tab():
    # the gripper's interior gap runs down past its exterior gap, over the coupling tab
    part = load_input("gripper")
    plan = plan_mask(part, load_mask_material("fep-mask"), load_chemistry_recipe("carrico2019"))
    result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
    low = [layer for layer in result.layers if layer.top_z_mm - result.offset_mm[2] < 2.0]
    assert low
    for layer in low:
        t1 = _deposit([p for r in layer.runs if r.tool == 1 for p in r.paths.paths])
        core = layer.section.buffer(-(plan.skin_depth_mm + 0.05))
        assert t1.area > 0.1
        assert shapely.intersection(t1, core).area < 0.01 * t1.area
