"""Robots: modules along the tube, protrusions seated in pockets, specs that must agree."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree

import manifold3d
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.errors import SpecError
from ipmcfab.geometry import (
    Assembly,
    assemble_robot,
    assembly_file,
    gripper,
    import_mesh,
    linear_actuator,
    load_input,
)
from ipmcfab.geometry.threemf import read_threemf
from ipmcfab.specs.robot import RobotSpec
from ipmcfab.specs.shapes import GripperSpec, LinearActuatorSpec

BODY = linear_actuator(LinearActuatorSpec(kind="linear_actuator", name="body"))
LEG = gripper(GripperSpec(kind="gripper", name="leg"))


def placed(assembly: Assembly, index: int) -> manifold3d.Manifold:
    letter, key, matrix = assembly.modules[index]
    mesh = assembly.parts[key].mesh.copy()
    mesh.apply_transform(matrix)
    return manifold3d.Manifold(
        manifold3d.Mesh64(
            vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float64),
            tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint64),
        )
    )


@pytest.mark.parametrize(
    ("preset", "chain"), [("crawler-lbbl", "LBBL"), ("crawler-lblbl", "LBLBL")]
)
def test_preset_robots(preset: str, chain: str) -> None:
    robot = load_input(preset)
    assert isinstance(robot, Assembly)
    assert "".join(letter for letter, _, _ in robot.modules) == chain
    assert set(robot.parts) == {"body", "leg"}
    x = [m[2][0, 3] for m in robot.modules]
    bodies = [x[i] for i, c in enumerate(chain) if c == "B"]
    assert np.all(np.diff(bodies) > 0)  # bodies rear to front along the tube axis


def test_each_protrusion_is_pressed_into_a_pocket() -> None:
    # The overlap of a leg and the body it plugs into is exactly the interference shell:
    # ((w + i)(d + i) - w d) * pocket height.
    robot = load_input("crawler-lbbl")
    assert isinstance(robot, Assembly)
    leg_spec = robot.parts["leg"].spec
    i, w, d, h = (
        leg_spec.interference_mm,
        leg_spec.pocket_width_mm,
        leg_spec.pocket_depth_mm,
        leg_spec.pocket_height_mm,
    )
    expected = ((w + i) * (d + i) - w * d) * h
    for leg, body in ((0, 1), (3, 2)):
        overlap = (placed(robot, leg) ^ placed(robot, body)).volume()
        assert overlap == pytest.approx(expected, rel=1e-6)
    # the legs sit around the tube: nothing of them within the bore
    tube_r = robot.info["tube_diameter_mm"] / 2
    leg_mesh = robot.parts["leg"].mesh.copy()
    leg_mesh.apply_transform(robot.modules[0][2])
    assert np.linalg.norm(leg_mesh.vertices[:, 1:], axis=1).min() >= tube_r
    # neighbouring bodies do not overlap
    assert (placed(robot, 1) ^ placed(robot, 2)).volume() == pytest.approx(0.0, abs=1e-9)


def test_overrides_reach_into_parts_and_chain(tmp_path: Path) -> None:
    robot = load_input("crawler-lbbl", ["chain=LBLBL", "body.wall_mm=0.6", "leg.height_mm=8"])
    assert isinstance(robot, Assembly)
    assert robot.spec.chain == "LBLBL"
    assert robot.parts["body"].info["wall_mm"] == 0.6
    assert robot.parts["leg"].info["height_mm"] == 8


def test_mismatched_pocket_names_the_number_to_change(tmp_path: Path) -> None:
    (tmp_path / "leg.toml").write_text('kind = "gripper"\nname = "leg"\npocket_width_mm = 2.5\n')
    robot = tmp_path / "robot.toml"
    robot.write_text('kind = "robot"\nname = "r"\nchain = "LBL"\nleg = "leg.toml"\n')
    with pytest.raises(SpecError, match=r"set pocket_width_mm = 3 in the leg spec"):
        load_input(robot)


def test_robot_part_of_wrong_kind(tmp_path: Path) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text('kind = "robot"\nname = "r"\nchain = "LB"\nleg = "linear-actuator"\n')
    with pytest.raises(SpecError, match="not a gripper"):
        load_input(robot)


def test_threemf_has_one_object_per_module(tmp_path: Path) -> None:
    robot = load_input("crawler-lblbl")
    assert isinstance(robot, Assembly)
    data = assembly_file(robot.name, robot.parts, robot.modules)
    path = tmp_path / "robot.3mf"
    path.write_bytes(data["crawler-lblbl.3mf"])
    with zipfile.ZipFile(path) as archive:
        model = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    objects = [el for el in model.iter() if el.tag.endswith("}object")]
    meshes = [o.get("name") for o in objects if any(c.tag.endswith("}mesh") for c in o)]
    assert sorted(meshes) == ["gripper", "linear-actuator"]  # each distinct part stored once
    assert len(objects) - len(meshes) == 5  # and one object per module
    items = read_threemf(path)
    assert len(items) == 5
    volumes = [mesh.volume for _, mesh in items]
    body, leg = robot.parts["body"].volume_mm3, robot.parts["leg"].volume_mm3
    assert volumes == pytest.approx([leg, body, leg, body, leg])
    for (_, mesh), (_, key, matrix) in zip(items, robot.modules, strict=True):
        expected = robot.parts[key].mesh.copy()
        expected.apply_transform(matrix)
        assert mesh.bounds == pytest.approx(expected.bounds, abs=1e-6)


chains = (
    st.lists(st.sampled_from("LB"), min_size=1, max_size=7)
    .map("".join)
    .filter(lambda c: "B" in c and "LL" not in c)
)


@pytest.mark.slow
@given(chains, st.floats(0.0, 5.0))
def test_any_valid_chain_assembles(chain: str, gap: float) -> None:
    spec = RobotSpec(kind="robot", name="r", chain=chain, module_gap_mm=gap)
    robot = assemble_robot(spec, BODY, LEG)
    assert "".join(m[0] for m in robot.modules) == chain
    solids = [placed(robot, i) for i in range(len(chain))]
    bodies = [i for i, c in enumerate(chain) if c == "B"]
    legs = [i for i, c in enumerate(chain) if c == "L"]
    leg_spec = LEG.spec
    w, d, h = leg_spec.pocket_width_mm, leg_spec.pocket_depth_mm, leg_spec.pocket_height_mm
    i = leg_spec.interference_mm
    shell = ((w + i) * (d + i) - w * d) * h
    for leg in legs:
        # each leg is pressed into exactly one body's pocket
        overlaps = [(solids[leg] ^ solids[b]).volume() for b in bodies]
        assert sorted(overlaps)[-1] == pytest.approx(shell, rel=1e-6)
        assert sum(overlaps) == pytest.approx(shell, rel=1e-6)
    for first, second in zip(bodies, bodies[1:], strict=False):
        assert (solids[first] ^ solids[second]).volume() == pytest.approx(0.0, abs=1e-9)
    expected_length = len(bodies) * BODY.info["length_mm"] + (len(bodies) - 1) * gap
    assert robot.info["length_mm"] == pytest.approx(expected_length)


def test_imported_assembly_is_the_union_of_its_modules(tmp_path: Path) -> None:
    robot = load_input("crawler-lbbl")
    assert isinstance(robot, Assembly)
    path = tmp_path / "robot.3mf"
    path.write_bytes(assembly_file(robot.name, robot.parts, robot.modules)["crawler-lbbl.3mf"])
    part = import_mesh(path)
    leg = robot.parts["leg"].spec
    i, w, d, h = leg.interference_mm, leg.pocket_width_mm, leg.pocket_depth_mm, leg.pocket_height_mm
    shell = ((w + i) * (d + i) - w * d) * h
    total = 2 * robot.parts["body"].volume_mm3 + 2 * robot.parts["leg"].volume_mm3
    assert part.mesh.is_watertight and part.info["bodies"] == 1
    assert part.volume_mm3 == pytest.approx(total - 2 * shell, rel=1e-6)
