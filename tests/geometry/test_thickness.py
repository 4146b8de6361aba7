"""Wall thickness from the mesh against solids whose thickness is known exactly."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from ipmcfab.geometry.thickness import face_thickness_mm, ray_hits


def test_box_thickness_is_its_sides() -> None:
    mesh = trimesh.creation.box((4.0, 2.0, 0.5))
    thickness = face_thickness_mm(mesh)
    axis = np.abs(mesh.face_normals).argmax(axis=1)
    assert thickness == pytest.approx(np.array([4.0, 2.0, 0.5])[axis])


def test_tube_wall_is_measured_not_assumed() -> None:
    # An annulus of radii 5 and 5.3 (wall 0.3) with 256 facets: radial rays see 0.3 (1 - O(dth^2)).
    tube = trimesh.creation.annulus(r_min=5.0, r_max=5.3, height=8.0, sections=256)
    thickness = face_thickness_mm(tube)
    lateral = np.abs(tube.face_normals[:, 2]) < 0.1
    assert np.all(np.abs(thickness[lateral] - 0.3) < 0.3 * 1e-3)
    assert thickness[~lateral] == pytest.approx(8.0)


def test_subset_of_faces_and_open_mesh() -> None:
    mesh = trimesh.creation.box((1.0, 1.0, 1.0))
    assert face_thickness_mm(mesh, np.array([0, 5])) == pytest.approx([1.0, 1.0])
    open_mesh = mesh.copy()
    # keep only the faces with normal +z: rays go down and meet nothing
    open_mesh.update_faces(open_mesh.face_normals[:, 2] > 0.5)
    assert np.all(np.isinf(face_thickness_mm(open_mesh)))


def test_ray_hits_edge_and_miss() -> None:
    tri = np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]])
    origins = np.array([[0.25, 0.25, 0.0], [0.5, 0.5, 0.0], [2.0, 2.0, 0.0]])
    directions = np.array([[0.0, 0.0, 1.0]] * 3)
    dist = ray_hits(origins, directions, tri, np.arange(3), np.zeros(3, dtype=int))
    assert dist[0] == pytest.approx(1.0) and dist[1] == pytest.approx(1.0)  # on the hypotenuse
    assert np.isinf(dist[2])
