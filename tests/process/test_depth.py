"""Penetration depth from the mesh against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from ipmcfab.errors import MeshError
from ipmcfab.geometry.part import Part
from ipmcfab.process.depth import penetration_depth
from tests.process.conftest import offset_ring


def test_plate_needs_half_its_thickness() -> None:
    result = penetration_depth(trimesh.creation.box((20.0, 10.0, 0.6)))
    assert result.depth_mm == pytest.approx(0.3, rel=0.02)
    assert abs(result.deepest_point_mm[2]) < 0.02  # on the mid-plane


def test_cube_needs_half_its_side_at_its_centre() -> None:
    result = penetration_depth(trimesh.creation.box((10.0, 10.0, 10.0)))
    assert result.depth_mm == pytest.approx(5.0, rel=0.02)
    assert np.linalg.norm(result.deepest_point_mm) < 0.1


def test_sphere_needs_its_radius() -> None:
    mesh = trimesh.creation.icosphere(2, 2.0)
    result = penetration_depth(mesh)
    # The inscribed radius of a convex polyhedron is its nearest face plane from the centre.
    planes = np.abs(np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles[:, 0]))
    assert result.depth_mm == pytest.approx(planes.min(), rel=1e-3)
    assert result.depth_mm == pytest.approx(2.0, rel=0.02)


def test_actuator_ring_needs_half_its_wall(actuator: Part) -> None:
    info = actuator.info
    ring = offset_ring(info["a_mm"], info["b_mm"], info["wall_mm"], info["height_mm"])
    result = penetration_depth(ring)
    assert result.depth_mm == pytest.approx(info["wall_mm"] / 2, rel=0.02)


def _winding_number(mesh: trimesh.Trimesh, point: np.ndarray) -> float:
    """Generalised winding number (1 inside, 0 outside), Van Oosterom & Strackee."""
    a, b, c = (mesh.triangles - point).transpose(1, 0, 2)
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", b, c) * la
        + np.einsum("ij,ij->i", c, a) * lb
    )
    return float(2 * np.arctan2(num, den).sum() / (4 * np.pi))


def test_preset_actuator_is_set_by_its_end_blocks(actuator: Part) -> None:
    # The ring needs wall/2 = 0.4 mm, but the end blocks are solid: under each pocket a
    # (height - pocket height) / 2 = 1.5 mm ball fits, and beside the pocket's lower edge,
    # against the ring's inner face, a slightly larger one (about 1.516 mm).
    info = actuator.info
    result = penetration_depth(actuator.mesh)
    under_pocket = (info["height_mm"] - info["pocket_height_mm"]) / 2
    assert under_pocket * (1 - 1e-6) <= result.depth_mm <= under_pocket * 1.02
    assert result.depth_mm > info["wall_mm"] / 2
    x = abs(result.deepest_point_mm[0])
    assert info["a_mm"] - info["wall_mm"] < x < info["length_mm"] / 2  # inside an end block
    # The reported point is inside and exactly that far from every triangle.
    point = np.array(result.deepest_point_mm)
    assert _winding_number(actuator.mesh, point) == pytest.approx(1.0, abs=1e-6)
    tri = actuator.mesh.triangles
    closest = trimesh.triangles.closest_point(tri, np.repeat(point[None], len(tri), axis=0))
    assert np.linalg.norm(closest - point, axis=1).min() == pytest.approx(result.depth_mm)


@settings(max_examples=8)
@given(
    sizes=st.tuples(*(st.floats(0.5, 12.0) for _ in range(3))),
    shift=st.tuples(*(st.floats(-50, 50) for _ in range(3))),
    angles=st.tuples(*(st.floats(0.0, 2 * np.pi) for _ in range(3))),
)
def test_any_box_needs_half_its_smallest_side(
    sizes: tuple[float, float, float],
    shift: tuple[float, float, float],
    angles: tuple[float, float, float],
) -> None:
    pose = trimesh.transformations.translation_matrix(shift) @ (
        trimesh.transformations.euler_matrix(*angles)
    )
    box = trimesh.creation.box(sizes, transform=pose)
    result = penetration_depth(box)
    assert result.depth_mm == pytest.approx(min(sizes) / 2, rel=0.02)
    # The reported point is inside, at least the depth away from every face.
    local = trimesh.transform_points(np.array([result.deepest_point_mm]), np.linalg.inv(pose))[0]
    assert np.all(np.abs(local) <= np.array(sizes) / 2 - result.depth_mm + 1e-6)
    assert result.depth_mm <= min(sizes) / 2 + 1e-9  # a certified inscribed ball, never more


def test_open_mesh_is_refused() -> None:
    box = trimesh.creation.box((1, 1, 1))
    box.update_faces(np.arange(len(box.faces) - 1))
    with pytest.raises(MeshError, match="not watertight"):
        penetration_depth(box)
