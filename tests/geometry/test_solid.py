"""Tagged solids: face regions survive manifold3d booleans; volumes are exact for prisms."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.geometry.solid import band, box, difference, to_trimesh, union


def square_band() -> tuple[np.ndarray, np.ndarray]:
    outer = np.array([[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]])
    return outer, outer / 2  # a square ring of wall 1


def test_band_is_a_closed_ring_with_tagged_sides() -> None:
    outer, inner = square_band()
    solid = band(outer, inner, 3.0, np.full(4, 1), np.full(4, 2), closed=True, first_id=0)
    mesh, regions = to_trimesh(solid)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(3.0 * (16 - 4))
    assert mesh.area_faces[regions == 1].sum() == pytest.approx(16 * 3.0)
    assert mesh.area_faces[regions == 2].sum() == pytest.approx(8 * 3.0)


def test_open_band_is_closed_by_end_faces() -> None:
    t = np.linspace(0, np.pi, 50)
    outer = 2 * np.stack([np.cos(t), np.sin(t)], axis=1)
    solid = band(
        outer, outer / 2, 1.0, np.ones(49, int), np.ones(49, int), closed=False, first_id=0
    )
    mesh, _ = to_trimesh(solid)
    assert mesh.is_watertight and mesh.volume > 0


def test_regions_survive_booleans() -> None:
    outer, inner = square_band()
    ring = band(outer, inner, 3.0, np.full(4, 1), np.full(4, 2), closed=True, first_id=0)
    lug = box(np.array([1.5, -0.5, 0.0]), np.array([4.0, 0.5, 3.0]), face_id=100)
    hole = box(np.array([3.0, -0.25, 1.0]), np.array([3.5, 0.25, 4.0]), face_id=101)
    mesh, regions = to_trimesh(difference(union(ring, lug), hole))
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(3.0 * 12 + 3.0 * 2.0 - 0.25 * 2.0)
    # the lug hides 1 x 3 of the +X outer side
    assert mesh.area_faces[regions == 1].sum() == pytest.approx(16 * 3.0 - 3.0)
    assert mesh.area_faces[regions == 2].sum() == pytest.approx(8 * 3.0)


def test_face_ids_must_not_collide() -> None:
    a = box(np.zeros(3), np.ones(3), face_id=7)
    b = box(np.ones(3) / 2, np.ones(3) * 2, face_id=7)
    with pytest.raises(ValueError, match="face ids"):
        union(a, b)
