"""Ellipse arc lengths, offsets and areas against independent dense-polyline computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from ipmcfab.geometry import ellipse


def dense_outline(a: float, b: float, offset: float = 0.0, n: int = 200_000) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return ellipse.point(a, b, t, offset)


def polyline_length(xy: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1).sum())


@pytest.mark.parametrize(("a", "b"), [(20, 8), (10, 10), (50, 5)])
def test_perimeter_matches_dense_polyline(a: float, b: float) -> None:
    # An inscribed polyline of 2e5 facets is short by < 1e-9 relative.
    assert ellipse.perimeter_mm(a, b) == pytest.approx(polyline_length(dense_outline(a, b)), 1e-8)


def test_circle_perimeter_is_2_pi_r() -> None:
    assert ellipse.perimeter_mm(7, 7) == pytest.approx(2 * math.pi * 7, rel=1e-14)


@pytest.mark.parametrize(("a", "b", "w"), [(20, 8, 0.8), (20, 8, 3.1), (30, 6, 0.1)])
def test_offset_perimeter_and_ring_area(a: float, b: float, w: float) -> None:
    inner = dense_outline(a, b, w)
    assert polyline_length(inner) == pytest.approx(
        ellipse.perimeter_mm(a, b) - 2 * math.pi * w, 1e-7
    )
    ring = Polygon(dense_outline(a, b)).area - Polygon(inner).area
    assert ellipse.ring_area_mm2(a, b, w) == pytest.approx(ring, rel=1e-6)


def test_offset_is_uniform() -> None:
    # Every inner point is exactly w from the outer curve (nearest point), not only along n.
    a, b, w = 20.0, 8.0, 1.5
    outer = cKDTree(dense_outline(a, b, n=400_000))
    t = np.linspace(0, 2 * math.pi, 97, endpoint=False)
    nearest, _ = outer.query(ellipse.point(a, b, t, w))
    assert np.allclose(nearest, w, rtol=1e-5)
    # The naive inner ellipse of semi-axes (a-w, b-w) is not uniform: its wall varies by > 10 %.
    naive_wall, _ = outer.query(np.stack([(a - w) * np.cos(t), (b - w) * np.sin(t)], axis=1))
    assert naive_wall.min() < 0.9 * w


@pytest.mark.parametrize("offset", [0.0, 1.2])
def test_arc_length_inverts(offset: float) -> None:
    a, b = 20.0, 8.0
    for s in (-3.0, 0.0, 5.0, 40.0, 130.0):
        t = ellipse.param_at_arc_length(a, b, s, offset)
        per = ellipse.perimeter_mm(a, b) - 2 * math.pi * offset
        wrapped = s - math.floor(s / per) * per
        assert float(ellipse.arc_length_mm(a, b, np.array(t % (2 * math.pi)), offset)) == (
            pytest.approx(wrapped, abs=1e-9)
        )


def test_arc_length_matches_polyline_piece() -> None:
    a, b, w = 20.0, 8.0, 0.8
    t = np.linspace(0.3, 1.9, 50_001)
    for offset in (0.0, w):
        xy = ellipse.point(a, b, t, offset)
        piece = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
        exact = ellipse.arc_length_mm(a, b, np.array([0.3, 1.9]), offset)
        assert piece == pytest.approx(exact[1] - exact[0], rel=1e-8)


@pytest.mark.parametrize(("x_start", "half_width"), [(19.6, 3.0), (19.6, 0.5), (15.0, 7.9)])
def test_cap_area_matches_shapely(x_start: float, half_width: float) -> None:
    a, b = 20.0, 8.0
    strip = Polygon(
        [(x_start, -half_width), (30, -half_width), (30, half_width), (x_start, half_width)]
    )
    expected = Polygon(dense_outline(a, b)).intersection(strip).area
    assert ellipse.cap_area_mm2(a, b, x_start, half_width) == pytest.approx(expected, rel=1e-6)


def test_polar_and_normal_parameters_round_trip() -> None:
    a, b = 20.0, 8.0
    phi = np.radians([10.0, 45.0, 135.0, 300.0])
    t = ellipse.param_of_polar_angle(a, b, phi)
    xy = ellipse.point(a, b, t)
    assert np.allclose(np.arctan2(xy[:, 1], xy[:, 0]) % (2 * math.pi), phi)
    nu = ellipse.normal_angle(a, b, t)
    assert np.allclose(ellipse.param_of_normal_angle(a, b, nu), t)
