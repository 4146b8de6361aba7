"""The robot's 3MF in two materials: every module's part and mask, tied to their materials."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
import trimesh

from ipmcfab.geometry import assembly_file, load_input
from ipmcfab.geometry.threemf import read_threemf

NS = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}


@pytest.fixture(scope="module")
def robot_3mf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from ipmcfab.workflow import build

    out = tmp_path_factory.mktemp("robot") / "out"
    build("crawler-lbbl", out, evaluations=2, mask_material="fep-mask")
    return out


def test_each_module_is_its_part_in_two_materials(robot_3mf: Path) -> None:
    path = robot_3mf / "robot" / "crawler-lbbl.3mf"
    with zipfile.ZipFile(path) as archive:
        root = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    bases = [b.get("name") for b in root.iterfind("m:resources/m:basematerials/m:base", NS)]
    assert sorted(bases) == ["fep-mask", "xr-resin"]  # one base per material
    objects = {o.get("id"): o for o in root.iterfind("m:resources/m:object", NS)}
    items = list(root.iterfind("m:build/m:item", NS))
    assembly = load_input("crawler-lbbl")
    assert len(items) == len(assembly.modules) == 4
    for item in items:
        parts = objects[item.get("objectid")].findall("m:components/m:component", NS)
        used = sorted(bases[int(objects[c.get("objectid")].get("pindex"))] for c in parts)
        assert used == ["fep-mask", "xr-resin"]
    # placed as the single-material assembly; each module's two solids make up its part
    plain_path = robot_3mf / "plain.3mf"
    plain_path.write_bytes(assembly_file("r", assembly.parts, assembly.modules)["r.3mf"])
    plain = read_threemf(plain_path)
    placed = read_threemf(path)
    assert [n for n, _ in placed] == [n for n, _ in plain]
    for (_, mesh), (_, whole) in zip(placed, plain, strict=True):
        np.testing.assert_allclose(mesh.bounds, whole.bounds, atol=1e-5)  # float32 solids
        assert mesh.volume == pytest.approx(whole.volume, rel=1e-5)
    for name in ("gripper", "linear-actuator"):
        stl = trimesh.load(robot_3mf / "parts" / name / f"{name}.stl")
        (_, body), (_, strips) = read_threemf(robot_3mf / "parts" / name / f"{name}.materials.3mf")
        own = [m for (n, m) in placed if n.endswith(name)]
        assert own and all(m.volume == pytest.approx(stl.volume, rel=1e-5) for m in own)
        assert body.is_watertight and strips.is_watertight and strips.volume > 0.5
