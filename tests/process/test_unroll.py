"""The unrolled SVG of the actuator: valid, to scale, every region and cut drawn."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from ipmcfab.errors import ProcessError
from ipmcfab.geometry.part import Part
from ipmcfab.process.segmentation import segment
from ipmcfab.process.unroll import unrolled_svg

NS = "{http://www.w3.org/2000/svg}"


def test_svg_is_to_scale_with_every_region_and_cut(actuator: Part) -> None:
    seg = segment(actuator, 0.5)
    root = ET.fromstring(unrolled_svg(actuator, seg))
    assert root.get("width", "").endswith("mm")
    width = float(root.get("width", "0mm")[:-2])
    assert width == pytest.approx(actuator.info["outer_perimeter_mm"] + 20.0, abs=0.01)
    titles = [g.findtext(f"{NS}title") for g in root.iter(f"{NS}g")]
    assert sorted(titles) == sorted(r.name for r in seg.regions)
    cut_bands = [r for r in root.iter(f"{NS}rect") if r.get("fill") == "white"]
    assert len(cut_bands) == 8
    assert {float(r.get("width", 0)) for r in cut_bands} == {1.0}
    # The unrolled triangles of a region cover its area (no triangle lost or doubled).
    for g in root.iter(f"{NS}g"):
        name = g.findtext(f"{NS}title")
        area = 0.0
        for poly in g.iter(f"{NS}polygon"):
            (x1, y1), (x2, y2), (x3, y3) = (
                tuple(map(float, p.split(","))) for p in poly.get("points", "").split()
            )
            area += abs((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1)) / 2
        region = next(r for r in seg.regions if r.name == name)
        assert area == pytest.approx(region.area_mm2, rel=0.01)


def test_svg_needs_a_linear_actuator(gripper_part: Part) -> None:
    with pytest.raises(ProcessError, match="linear actuator"):
        unrolled_svg(gripper_part, segment(gripper_part, 0.5))
