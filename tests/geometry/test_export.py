"""Output files: region-coloured PLY and regions JSON agree with the part."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
import trimesh

from ipmcfab.geometry import gripper, part_files
from ipmcfab.geometry.export import REGION_COLOURS
from ipmcfab.specs.shapes import GripperSpec


def test_part_files_agree_with_the_part() -> None:
    part = gripper(GripperSpec(kind="gripper", name="g"))
    files = part_files(part)
    assert set(files) == {"g.stl", "g.regions.ply", "g.regions.json"}
    stl = trimesh.load(io.BytesIO(files["g.stl"]), file_type="stl")
    assert stl.volume == pytest.approx(part.volume_mm3, rel=1e-6)
    ply = trimesh.load(io.BytesIO(files["g.regions.ply"]), file_type="ply", process=False)
    colours = np.asarray(ply.visual.face_colors)[:, :3]
    assert np.array_equal(colours, REGION_COLOURS[part.face_regions])
    doc = json.loads(files["g.regions.json"])
    seen = np.concatenate([r["faces"] for r in doc["regions"]])
    assert np.array_equal(np.sort(seen), np.arange(len(part.mesh.faces)))
    for region in doc["regions"]:
        area = part.mesh.area_faces[region["faces"]].sum()
        assert region["area_mm2"] == pytest.approx(area)
    pairs = {r["name"]: r["pair"] for r in doc["regions"]}
    assert pairs == {
        "none": None,
        "exterior-0": 0,
        "exterior-1": 1,
        "interior-0": 0,
        "interior-1": 1,
    }
    assert "opens" in doc["regions"][1]["polarity"]
