"""The gripper against closed forms: volume, region areas, wall, topology, polarity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from pydantic import ValidationError
from shapely.geometry import Point, Polygon, box

from ipmcfab.geometry import face_thickness_mm, gripper
from ipmcfab.geometry.part import Part
from ipmcfab.specs.shapes import GripperSpec


def spec(**fields: object) -> GripperSpec:
    return GripperSpec(kind="gripper", name="g", **fields)  # type: ignore[arg-type]


@st.composite
def gripper_specs(draw: st.DrawFn) -> GripperSpec:
    tube = draw(st.floats(1.0, 150.0))
    clearance = draw(st.floats(0.0, 2.0))
    r_in = tube / 2 + clearance
    # Walls up to 1.5x the bore radius: beyond 2x, a ray from the last facet of an arm tip
    # leaves through the radial cut before reaching the inner face (a real, tip-only effect).
    wall = min(draw(st.floats(0.1, 4.0)), 1.5 * r_in)
    height = draw(st.floats(1.0, 20.0))
    pocket_width = draw(st.floats(0.5, 1.6 * (r_in + wall)))
    pocket_depth = height * draw(st.floats(0.2, 0.9))
    try:
        return spec(
            tube_diameter_mm=tube,
            clearance_mm=clearance,
            wall_mm=wall,
            height_mm=height,
            opening_gap_mm=r_in * draw(st.floats(0.1, 1.5)),
            electrode_gap_mm=min(1.5, pocket_width, r_in) * draw(st.floats(0.05, 1.0)),
            pocket_width_mm=pocket_width,
            pocket_depth_mm=pocket_depth,
            pocket_height_mm=draw(st.floats(0.5, 10.0)),
            interference_mm=draw(st.floats(0.0, 0.3)),
            resolution_deg=draw(st.sampled_from([2.0, 3.0, 4.0])),
        )
    except ValidationError:
        assume(False)
        raise


def shapely_volume(s: GripperSpec) -> float:
    """Independent of the library: polygon areas from shapely (fine circles)."""
    r_in, r_out = s.inner_radius_mm, s.outer_radius_mm
    ring = Point(0, 0).buffer(r_out, 4096).difference(Point(0, 0).buffer(r_in, 4096))
    half = math.asin(s.opening_gap_mm / (2 * r_in))
    far = 10 * r_out
    wedge = Polygon(
        [
            (0, 0),
            (far * math.cos(-math.pi / 2 - half), far * math.sin(-math.pi / 2 - half)),
            (far * math.cos(-math.pi / 2 + half), far * math.sin(-math.pi / 2 + half)),
        ]
    )
    arms = ring.difference(wedge)
    pw = s.pocket_width_mm + s.interference_mm
    tab = box(-pw / 2, r_in + s.wall_mm / 2, pw / 2, r_out + s.pocket_height_mm)
    depth = s.pocket_depth_mm + s.interference_mm
    return s.height_mm * arms.area + depth * tab.difference(arms).area


def ring_wall_faces(part: Part) -> np.ndarray:
    """Plated faces outside the protrusion's strip (there the wall is backed by the tab)."""
    c = part.mesh.triangles_center
    strip = (np.abs(c[:, 0]) < part.info["protrusion_width_mm"] / 2 + 1e-6) & (c[:, 1] > 0)
    return np.flatnonzero((part.face_regions > 0) & ~strip)


@pytest.mark.slow
@given(gripper_specs())
def test_gripper_matches_closed_forms(s: GripperSpec) -> None:
    part = gripper(s)
    mesh = part.mesh
    assert mesh.is_watertight
    assert mesh.is_winding_consistent and mesh.volume > 0
    assert mesh.body_count == 1
    assert part.volume_mm3 == pytest.approx(shapely_volume(s), rel=5e-3)
    assert part.info["volume_mm3"] == pytest.approx(shapely_volume(s), rel=1e-4)
    closed = part.info["exterior_area_mm2"] + part.info["interior_area_mm2"]
    for index, expected in enumerate(closed, start=1):
        assert part.region_area_mm2(index) == pytest.approx(expected, rel=1e-2)
    wall = face_thickness_mm(mesh, ring_wall_faces(part))
    assert np.all(np.abs(wall / s.wall_mm - 1) < 1e-2)


def test_two_arms_two_pairs_and_polarity() -> None:
    part = gripper(spec())
    plated = [r for r in part.regions if r.plated]
    assert sorted((r.side, r.pair) for r in plated) == [
        ("exterior", 0),
        ("exterior", 1),
        ("interior", 0),
        ("interior", 1),
    ]
    assert all("exterior anode: opens" in r.polarity for r in plated)
    assert all("cathode: closes" in r.polarity for r in plated)
    c = part.mesh.triangles_center
    for region in plated:
        x = c[part.face_regions == region.index, 0]
        # pair 0 is the right arm, pair 1 the left arm
        assert np.all(x > 0) if region.pair == 0 else np.all(x < 0)


def test_fits_the_tube_with_clearance_and_opening() -> None:
    s = spec(tube_diameter_mm=12.0, clearance_mm=0.4, opening_gap_mm=5.0)
    part = gripper(s)
    radius = np.linalg.norm(part.mesh.vertices[:, :2], axis=1)
    assert radius.min() == pytest.approx(6.4, rel=1e-3)
    # Nothing of the gripper lies within the opening at the front (-Y).
    v = part.mesh.vertices
    front = v[v[:, 1] < -1.0]
    inner = front[np.linalg.norm(front[:, :2], axis=1) < 6.4 + 1e-6]
    assert np.all(np.abs(inner[:, 0]) >= 2.5 - 1e-6)


def test_protrusion_is_pocket_plus_interference() -> None:
    s = spec(pocket_width_mm=3.0, pocket_depth_mm=2.0, pocket_height_mm=3.0, interference_mm=0.15)
    part = gripper(s)
    v = part.mesh.vertices
    tip = v[v[:, 1] > s.outer_radius_mm + 1e-6]
    assert np.ptp(tip[:, 0]) == pytest.approx(3.15)
    assert np.ptp(tip[:, 2]) == pytest.approx(2.15)
    assert tip[:, 1].max() == pytest.approx(s.outer_radius_mm + 3.0)


@pytest.mark.parametrize(
    ("fields", "fragment"),
    [
        ({"tube_diameter_mm": 0.0}, "tube_diameter_mm"),
        ({"wall_mm": -0.5}, "wall_mm"),
        ({"interference_mm": 2.5}, "larger than the pocket"),
        ({"pocket_depth_mm": 6.0}, "height_mm"),
        ({"opening_gap_mm": 11.0}, "opening_gap_mm"),
        ({"pocket_width_mm": 20.0}, "wider than the ring"),
        ({"electrode_gap_mm": 4.0}, "electrode_gap_mm"),
        ({"arms": 3}, "arms"),
    ],
)
def test_invalid_specs_name_the_field(fields: dict[str, object], fragment: str) -> None:
    with pytest.raises(ValidationError, match=fragment):
        spec(**fields)
