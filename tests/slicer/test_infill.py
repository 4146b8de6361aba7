"""Rectilinear infill: exactly the spacing apart, turning 90 degrees every layer."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from ipmcfab.slicer.infill import infill_paths, layer_angle_deg, rectilinear_lines


def _offsets(segments: list[np.ndarray], angle_deg: float) -> np.ndarray:
    normal = np.array([-np.sin(np.radians(angle_deg)), np.cos(np.radians(angle_deg))])
    return np.sort([float(seg[0] @ normal) for seg in segments])


@pytest.mark.parametrize("angle", [0.0, 45.0, 90.0, 135.0, 30.0])
def test_lines_are_exactly_one_spacing_apart(angle: float) -> None:
    area = shapely.box(0, 0, 10, 7)
    segs = rectilinear_lines(area, area, 0.4285, angle)
    gaps = np.diff(_offsets(segs, angle))
    assert np.allclose(gaps, 0.4285, atol=1e-9)
    for seg in segs:  # parallel to the angle
        d = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
        a = np.radians(angle)
        assert abs(d[0] * np.sin(a) - d[1] * np.cos(a)) < 1e-9


def test_lines_tile_the_area_width() -> None:
    area = shapely.box(0, 0, 10, 4.285)  # exactly 10 spacings tall
    segs = rectilinear_lines(area, area, 0.4285, 0.0)
    offsets = _offsets(segs, 0.0)
    assert len(segs) == 10
    assert offsets[0] == pytest.approx(0.4285 / 2) and offsets[-1] == pytest.approx(
        4.285 - 0.4285 / 2
    )


def test_overlap_extends_line_ends_into_the_loop() -> None:
    area = shapely.box(0, 0, 10, 4.285)
    paths = infill_paths(area, area, 0.4285, 0.45, 0.045, 1.0, 0.0)
    for p in paths:
        assert p.points[:, 0].min() == pytest.approx(-0.045) and p.points[
            :, 0
        ].max() == pytest.approx(10.045)
        assert p.role == "solid_infill"


def test_sparse_infill_outside_solid_areas() -> None:
    area = shapely.box(0, 0, 10, 10)
    solid = shapely.box(0, 0, 10, 2)
    paths = infill_paths(area, solid, 0.4, 0.45, 0.0, 0.5, 0.0)
    roles = {p.role for p in paths}
    assert roles == {"solid_infill", "infill"}
    sparse = _offsets([p.points for p in paths if p.role == "infill"], 0.0)
    assert np.allclose(np.diff(sparse), 0.8)


def test_direction_alternates_by_layer() -> None:
    assert [layer_angle_deg(45.0, i) for i in range(4)] == [45.0, 135.0, 45.0, 135.0]


@pytest.mark.parametrize("seed", range(12))
def test_lines_are_the_clip_cut_along_each_scanline(seed: int) -> None:
    """Oracle: shapely's own cut of each full scanline by the clip, on random polygons with
    holes and concave notches, at a random angle."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(5, 40))
    turn = np.sort(rng.uniform(0, 2 * np.pi, k))
    outer = np.column_stack([np.cos(turn), np.sin(turn)]) * rng.uniform(2, 9, (k, 1))
    area = shapely.make_valid(shapely.Polygon(outer)).buffer(0)
    for _ in range(int(rng.integers(0, 3))):
        area = area.difference(shapely.Point(rng.uniform(-3, 3, 2)).buffer(rng.uniform(0.3, 1.5)))
    area = max(shapely.get_parts(area), key=lambda p: p.area)
    clip = area.buffer(0.05, join_style="mitre", mitre_limit=2.0)
    angle, spacing = float(rng.uniform(0, 180)), 0.4285
    got = rectilinear_lines(area, clip, spacing, angle)
    a = np.radians(angle)
    along, normal = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    ys = shapely.get_coordinates(area) @ normal
    count = max(1, round(float(np.ptp(ys)) / spacing))
    first = ys.min() + (np.ptp(ys) - count * spacing) / 2 + spacing / 2
    expected = []
    for offset in first + spacing * np.arange(count):
        centre = offset * normal
        line = shapely.LineString([centre - 50 * along, centre + 50 * along])
        for piece in shapely.get_parts(shapely.intersection(line, clip)):
            if isinstance(piece, shapely.LineString) and piece.length > 1e-3:
                expected.append(np.asarray(piece.coords)[[0, -1]])
    assert len(got) == len(expected)
    key = lambda s: (round(float(s[0] @ normal), 6), round(float(min(s @ along)), 6))  # noqa: E731
    for g, e in zip(sorted(got, key=key), sorted(expected, key=key), strict=True):
        g, e = g[np.argsort(g @ along)], e[np.argsort(e @ along)]
        assert np.allclose(g, e, atol=1e-7)
