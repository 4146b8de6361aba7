"""The robot's 3MF in two materials: every module's part and mask, tied to their materials."""

from __future__ import annotations

import io
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest

from ipmcfab.geometry import assembly_file, load_input
from ipmcfab.geometry.threemf import read_threemf
from ipmcfab.process.masking import plan_mask
from ipmcfab.slicer.masked import slice_masked
from ipmcfab.slicer.masksolid import material_solids
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer
from ipmcfab.workflow.masked_slice import masked_assembly_3mf

NS = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory):
    robot = load_input("crawler-lbbl")
    mask, recipe = load_mask_material("fep-mask"), load_chemistry_recipe("carrico2019")
    solids = {}
    for part in robot.parts.values():
        plan = plan_mask(part, mask, recipe)
        result = slice_masked(part, load_material("xr-resin"), plan, load_printer("ipmc-printer"))
        solids[part.name] = material_solids(result)
    data = masked_assembly_3mf(robot, solids, "xr-resin", "fep-mask")
    path = tmp_path_factory.mktemp("robot") / "robot.3mf"
    path.write_bytes(data)
    return robot, solids, data, path


def test_each_module_is_its_part_in_two_materials(robot) -> None:
    assembly, solids, data, path = robot
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        root = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    bases = [b.get("name") for b in root.iterfind("m:resources/m:basematerials/m:base", NS)]
    objects = {o.get("id"): o for o in root.iterfind("m:resources/m:object", NS)}
    items = list(root.iterfind("m:build/m:item", NS))
    assert sorted(bases) == ["fep-mask", "xr-resin"]  # one base per material
    assert len(items) == len(assembly.modules) == 4
    for item in items:
        parts = objects[item.get("objectid")].findall("m:components/m:component", NS)
        used = sorted(bases[int(objects[c.get("objectid")].get("pindex"))] for c in parts)
        assert used == ["fep-mask", "xr-resin"]
    # placed as the single-material assembly, and each module's two solids make its part
    plain = dict(read_threemf_bytes(assembly_file("r", assembly.parts, assembly.modules)["r.3mf"]))
    for (name, mesh), (_, key, _) in zip(read_threemf(path), assembly.modules, strict=True):
        whole = plain[name]
        np.testing.assert_allclose(mesh.bounds, whole.bounds, atol=1e-5)  # float32 solids
        assert mesh.volume == pytest.approx(whole.volume, rel=1e-5)
        body, strips = solids[assembly.parts[key].name]
        assert body.is_watertight and strips.is_watertight and strips.volume > 0.5


def read_threemf_bytes(data: bytes):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "a.3mf"
        path.write_bytes(data)
        return read_threemf(path)


def test_a_masked_robot_build_writes_its_3mf_in_two_materials(tmp_path) -> None:
    from ipmcfab.workflow import build

    out = tmp_path / "out"
    build("crawler-lbbl", out, evaluations=2, mask_material="fep-mask")
    with zipfile.ZipFile(out / "robot" / "crawler-lbbl.3mf") as archive:
        root = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    bases = sorted(b.get("name") for b in root.iterfind("m:resources/m:basematerials/m:base", NS))
    assert bases == ["fep-mask", "xr-resin"]
    placed = read_threemf(out / "robot" / "crawler-lbbl.3mf")
    parts = {name: trimesh_volume(out / "parts" / name / f"{name}.stl") for name in PARTS}
    order = ("gripper", "linear-actuator", "linear-actuator", "gripper")  # L B B L
    assert [m.volume for _, m in placed] == pytest.approx([parts[n] for n in order], rel=1e-5)


PARTS = ("gripper", "linear-actuator")


def trimesh_volume(path) -> float:
    import trimesh

    return float(trimesh.load(path).volume)
