"""The stdlib 3MF writer and reader: objects, build items and their transforms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from ipmcfab.errors import MeshError
from ipmcfab.geometry import import_mesh
from ipmcfab.geometry.threemf import read_threemf, threemf_bytes


def cube(size: float = 10.0) -> trimesh.Trimesh:
    return trimesh.creation.box((size, size, size))


def test_threemf_round_trip_keeps_items(tmp_path: Path) -> None:
    shift = np.eye(4)
    shift[:3, 3] = [30.0, 0.0, 0.0]
    data = threemf_bytes({"c": cube()}, [("first", "c", np.eye(4)), ("second", "c", shift)])
    path = tmp_path / "two.3mf"
    path.write_bytes(data)
    items = read_threemf(path)
    assert [name for name, _ in items] == ["first", "second"]
    assert items[1][1].bounds[0, 0] == pytest.approx(25.0)
    part = import_mesh(path)
    assert part.volume_mm3 == pytest.approx(2000.0) and part.info["bodies"] == 2


def test_rotation_round_trips(tmp_path: Path) -> None:
    matrix = trimesh.transformations.rotation_matrix(0.7, [1, 2, 3])
    matrix[:3, 3] = [1.0, -2.0, 3.0]
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    path = tmp_path / "r.3mf"
    path.write_bytes(threemf_bytes({"b": box}, [("b0", "b", matrix)]))
    ((_, mesh),) = read_threemf(path)
    assert mesh.vertices == pytest.approx(trimesh.transform_points(box.vertices, matrix))


def test_missing_object_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown object"):
        threemf_bytes({"b": cube()}, [("x", "nope", np.eye(4))])
    path = tmp_path / "bad.3mf"
    path.write_bytes(b"PK not really")
    with pytest.raises(MeshError, match="bad.3mf"):
        read_threemf(path)


def test_same_assembly_gives_the_same_bytes(monkeypatch: pytest.MonkeyPatch) -> None:
    import time

    first = threemf_bytes({"c": cube()}, [("only", "c", np.eye(4))])
    later = time.time() + 3600.0
    monkeypatch.setattr(time, "time", lambda: later)
    monkeypatch.setattr(time, "localtime", lambda *_: time.gmtime(later))
    assert threemf_bytes({"c": cube()}, [("only", "c", np.eye(4))]) == first
