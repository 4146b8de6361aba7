"""Mesh import: formats, repairs that work, and clear refusals for what cannot be repaired."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from ipmcfab.errors import MeshError
from ipmcfab.geometry import import_mesh


def cube(size: float = 10.0) -> trimesh.Trimesh:
    return trimesh.creation.box((size, size, size))


def write(mesh: trimesh.Trimesh, path: Path) -> Path:
    mesh.export(path)
    return path


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_clean_mesh_round_trips(tmp_path: Path, suffix: str) -> None:
    part = import_mesh(write(cube(), tmp_path / f"cube{suffix}"))
    assert part.kind == "mesh" and part.name == "cube"
    assert part.volume_mm3 == pytest.approx(1000.0)
    assert part.regions[0].name == "surface" and part.plated_area_mm2 == pytest.approx(600.0)
    assert part.info["bodies"] == 1


def test_cube_with_a_deleted_face_is_repaired(tmp_path: Path) -> None:
    broken = cube()
    broken.update_faces(np.arange(len(broken.faces)) != 0)
    assert not broken.is_watertight
    part = import_mesh(write(broken, tmp_path / "broken.stl"))
    assert part.mesh.is_watertight and part.mesh.is_winding_consistent
    assert part.volume_mm3 == pytest.approx(1000.0)
    assert any("hole" in r for r in part.info["repairs"])


def test_cube_missing_a_whole_side_is_repaired(tmp_path: Path) -> None:
    broken = cube()
    top = broken.face_normals[:, 2] > 0.5
    broken.update_faces(~top)
    part = import_mesh(write(broken, tmp_path / "open.stl"))
    assert part.mesh.is_watertight and part.volume_mm3 == pytest.approx(1000.0)


def test_large_hole_is_refused_clearly(tmp_path: Path) -> None:
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=5.0)
    sphere.update_faces(sphere.triangles_center[:, 2] < 3.0)  # cut a large cap off
    with pytest.raises(MeshError, match="not watertight") as info:
        import_mesh(write(sphere, tmp_path / "cap.stl"))
    assert "cap.stl" in str(info.value) and "\n" not in str(info.value)


def test_flipped_faces_and_inside_out_bodies_are_fixed(tmp_path: Path) -> None:
    mesh = cube()
    faces = mesh.faces.copy()
    faces[:3] = faces[:3, ::-1]
    mixed = trimesh.Trimesh(mesh.vertices, faces, process=False)
    part = import_mesh(write(mixed, tmp_path / "mixed.obj"))
    assert part.mesh.is_winding_consistent and part.volume_mm3 == pytest.approx(1000.0)
    inside_out = cube()
    inside_out.invert()
    part = import_mesh(write(inside_out, tmp_path / "inverted.ply"))
    assert part.volume_mm3 == pytest.approx(1000.0)


def test_face_groups_become_regions(tmp_path: Path) -> None:
    mesh = cube()
    top = np.flatnonzero(mesh.face_normals[:, 2] > 0.5)
    bottom = np.flatnonzero(mesh.face_normals[:, 2] < -0.5)
    path = write(mesh, tmp_path / "cube.ply")
    part = import_mesh(path, face_groups={"exterior-0": top, "interior-0": bottom})
    assert [r.name for r in part.regions] == ["none", "exterior-0", "interior-0"]
    assert part.regions[2].side == "interior" and part.regions[2].pair == 0
    assert part.region_area_mm2(1) == pytest.approx(100.0)
    assert part.region_area_mm2(0) == pytest.approx(400.0)
    with pytest.raises(MeshError, match="outside"):
        import_mesh(path, face_groups={"x": [999]})
    # A face in two groups once went silently to the later one.
    with pytest.raises(MeshError, match=f"face {top[0]} is in face groups 'a' and 'b'"):
        import_mesh(path, face_groups={"a": top, "b": [top[0]]})


@pytest.mark.parametrize(
    ("name", "content", "fragment"),
    [
        ("garbage.stl", b"solid nonsense\nthis is not an stl\n", "cube"),
        ("empty.obj", b"", "no triangles"),
        ("model.step", b"ISO-10303-21;", "unsupported mesh format"),
        ("fake.3mf", b"not a zip", "cannot read 3MF"),
        # Random bytes once gave "No module named 'charset_normalizer'".
        ("noise.stl", bytes(range(256)) * 12, "not a readable STL file"),
    ],
)
def test_unreadable_files_are_clear_errors(
    tmp_path: Path, name: str, content: bytes, fragment: str
) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshError) as info:
        import_mesh(path)
    message = str(info.value)
    assert name in message and "\n" not in message
    if fragment != "cube":
        assert fragment in message


def test_flat_sheet_has_no_volume(tmp_path: Path) -> None:
    # Two triangles back to back: closed, but encloses nothing.
    vertices = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0]], dtype=float)
    sheet = trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 1]], process=False)
    with pytest.raises(MeshError):
        import_mesh(write(sheet, tmp_path / "sheet.stl"))
