"""Exact point-to-surface distance: against brute force over every triangle."""

from __future__ import annotations

import numpy as np
import trimesh

from ipmcfab.process.distance import SurfaceDistance, covering_samples
from tests.process.conftest import offset_ring


def _brute(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    tri = np.asarray(mesh.triangles)
    n, m = len(points), len(tri)
    closest = trimesh.triangles.closest_point(np.tile(tri, (n, 1, 1)), np.repeat(points, m, axis=0))
    return np.linalg.norm(closest - np.repeat(points, m, axis=0), axis=1).reshape(n, m).min(1)


def test_distance_equals_brute_force_on_a_tube_with_slivers() -> None:
    mesh = offset_ring(12.0, 6.0, 1.0, 20.0)  # full-height sliver triangles
    rng = np.random.default_rng(1)
    points = rng.uniform(mesh.bounds[0] - 2, mesh.bounds[1] + 2, size=(80, 3))
    surface = SurfaceDistance(mesh, target_samples=4000)
    near = surface.nearest(points)
    np.testing.assert_allclose(near.distance_mm, _brute(mesh, points), rtol=0, atol=1e-9)
    # The returned point lies on the returned face, at the returned distance.
    np.testing.assert_allclose(
        np.linalg.norm(near.point_mm - points, axis=1), near.distance_mm, atol=1e-9
    )


def test_distance_equals_brute_force_at_a_sphere_centre() -> None:
    mesh = trimesh.creation.icosphere(2, 3.0)
    points = np.array([[0.0, 0.0, 0.0], [0.1, -0.2, 0.05], [5.0, 0.0, 0.0]])
    got = SurfaceDistance(mesh).distance(points)
    np.testing.assert_allclose(got, _brute(mesh, points), atol=1e-9)


def test_cover_samples_lie_on_their_triangles_and_cover_them() -> None:
    tri = np.array([[[0, 0, 0], [10, 0, 0], [0, 0.5, 0]]], dtype=float)
    points, face = covering_samples(tri, 0.25)
    assert (face == 0).all()
    assert np.all(points[:, 2] == 0) and np.all(points[:, 0] / 10 + points[:, 1] / 0.5 <= 1 + 1e-9)
    rng = np.random.default_rng(0)
    bary = rng.dirichlet(np.ones(3), size=500)
    inside = bary @ tri[0]
    gap = np.linalg.norm(inside[:, None] - points[None], axis=2).min(axis=1)
    assert gap.max() <= 2 * 0.25


def test_distance_equals_brute_force_near_a_rod_axis() -> None:
    # Points near the core circle of a torus see a whole ring of triangles at nearly one
    # distance: the crowded branch (more than 2048 triangles) must still be exact.
    mesh = trimesh.creation.torus(10.0, 2.0, major_sections=72, minor_sections=36)
    assert len(mesh.faces) > 2048
    rng = np.random.default_rng(2)
    angle = rng.uniform(0, 2 * np.pi, 20)
    points = np.c_[10 * np.cos(angle), 10 * np.sin(angle), np.zeros(20)]
    points += rng.normal(scale=0.2, size=points.shape)
    got = SurfaceDistance(mesh).distance(points)
    np.testing.assert_allclose(got, _brute(mesh, points), atol=1e-9)
