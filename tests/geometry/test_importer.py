"""Mesh import: formats, repairs that work, and clear refusals for what cannot be repaired."""

from __future__ import annotations

import sys
import types
from pathlib import Path

import numpy as np
import pytest
import trimesh

from ipmcfab.errors import MeshError, RepairWarning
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
    with pytest.warns(RepairWarning, match="filled 1 small flat hole") as caught:
        part = import_mesh(write(broken, tmp_path / "broken.stl"))
    assert part.mesh.is_watertight and part.mesh.is_winding_consistent
    assert part.volume_mm3 == pytest.approx(1000.0)
    assert any("hole" in r for r in part.info["repairs"])
    # One line: what changed, and the volume as read (the open surface) and repaired.
    (line,) = [str(w.message) for w in caught]
    assert line == part.info["repair_warning"] and "\n" not in line
    assert "broken.stl" in line and line.endswith("mm^3 as read, 1000 mm^3 repaired")


def test_cube_missing_a_whole_side_is_repaired(tmp_path: Path) -> None:
    broken = cube()
    top = broken.face_normals[:, 2] > 0.5
    broken.update_faces(~top)
    with pytest.warns(RepairWarning):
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
    with pytest.warns(RepairWarning, match="flipped"):
        part = import_mesh(write(mixed, tmp_path / "mixed.obj"))
    assert part.mesh.is_winding_consistent and part.volume_mm3 == pytest.approx(1000.0)
    inside_out = cube()
    inside_out.invert()
    with pytest.warns(RepairWarning, match="-1000 mm\\^3 as read, 1000 mm\\^3 repaired"):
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


def test_bytes_that_are_no_stl_are_refused_alike_with_an_encoding_guesser(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """trimesh guesses the encoding of such bytes with charset_normalizer when it is
    installed (it comes with requests): the error must not depend on it."""
    guesser = types.ModuleType("charset_normalizer")
    guesser.detect = lambda data: {"encoding": "latin-1", "confidence": 1.0}  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "charset_normalizer", guesser)
    path = tmp_path / "noise.stl"
    path.write_bytes(bytes(range(256)) * 12)
    with pytest.raises(MeshError, match="not a readable STL file"):
        import_mesh(path)
    # a real binary STL whose header happens to begin with "solid" is still read
    box = trimesh.creation.box([1.0, 2.0, 3.0])
    data = bytearray(trimesh.exchange.stl.export_stl(box))
    data[:5] = b"solid"
    path.write_bytes(bytes(data))
    assert len(import_mesh(path).mesh.faces) == len(box.faces)


def test_flat_sheet_has_no_volume(tmp_path: Path) -> None:
    # Two triangles back to back: closed, but encloses nothing.
    vertices = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0]], dtype=float)
    sheet = trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 1]], process=False)
    with pytest.raises(MeshError):
        import_mesh(write(sheet, tmp_path / "sheet.stl"))


def test_a_clean_mesh_warns_of_nothing(tmp_path: Path) -> None:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        part = import_mesh(write(cube(), tmp_path / "clean.stl"))  # STL duplicates vertices
    assert part.info["repair_warning"] is None


def test_a_hole_that_is_not_flat_is_refused(tmp_path: Path) -> None:
    # Two triangles of two different sides: the hole's four edges do not lie in a plane, and
    # a fan over it cut 83 mm^3 out of the 1000 mm^3 box (the slicer then extruded 930 mm^3).
    box = cube()
    sides = np.flatnonzero(np.abs(box.face_normals[:, 0]) > 0.5)[:1].tolist()
    sides += np.flatnonzero(np.abs(box.face_normals[:, 1]) > 0.5)[:1].tolist()
    broken = trimesh.Trimesh(box.vertices, np.delete(box.faces, sides, axis=0), process=False)
    if broken.is_watertight:  # pragma: no cover - the two triangles must leave one hole
        pytest.skip("construction left no hole")
    with pytest.raises(MeshError, match="not flat") as info:
        import_mesh(write(broken, tmp_path / "open.stl"))
    assert "open.stl" in str(info.value)


def test_overlapping_bodies_are_united_and_the_warning_gives_both_volumes(tmp_path: Path) -> None:
    a = cube()
    b = cube()
    b.apply_translation((5.0, 5.0, 5.0))  # overlaps a by a 5 mm cube
    with pytest.warns(RepairWarning, match="united 2 overlapping bodies") as caught:
        part = import_mesh(write(trimesh.util.concatenate([a, b]), tmp_path / "two.stl"))
    assert part.volume_mm3 == pytest.approx(2000.0 - 125.0)  # inclusion-exclusion
    assert "volume 2000 mm^3 as read, 1875 mm^3 repaired" in str(caught[0].message)
    with pytest.raises(MeshError, match="face groups cannot follow"):
        import_mesh(tmp_path / "two.stl", {"surface-0": [0, 1]})
    apart = cube()
    apart.apply_translation((20.0, 0.0, 0.0))  # two separate bodies are left alone
    part = import_mesh(write(trimesh.util.concatenate([cube(), apart]), tmp_path / "apart.stl"))
    assert part.volume_mm3 == pytest.approx(2000.0) and part.info["bodies"] == 2


def test_a_surface_through_itself_is_refused(tmp_path: Path) -> None:
    box = cube()
    vertices = box.vertices.copy()
    corner = int(np.argmax(vertices.sum(axis=1)))
    vertices[corner] = [0.0, 0.0, -15.0]  # pull a top corner down through the bottom
    crossed = trimesh.Trimesh(vertices, box.faces, process=False)
    assert crossed.is_watertight and crossed.volume > 0  # closed, and a plausible volume
    with pytest.raises(MeshError, match="passes through itself"):
        import_mesh(write(crossed, tmp_path / "crossed.stl"))
