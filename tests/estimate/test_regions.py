"""Electrode-pair geometry measured on meshes, against the generators' closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from ipmcfab.errors import MeshError
from ipmcfab.estimate.regions import (
    angular_span_rad,
    measured_wall_mm,
    pair_regions,
    region_components,
    region_squares,
)
from ipmcfab.geometry import load_input
from ipmcfab.geometry.part import Part

from .rings import ring_part


def test_pairs_of_the_hand_built_ring() -> None:
    regions = pair_regions(ring_part())
    assert regions.pairs == (0, 1, 2, 3)
    assert regions.exterior == (1, 2, 3, 4)
    assert regions.interior == (5, 6, 7, 8)


def test_squares_of_a_ring_sector_are_its_arc_over_its_height() -> None:
    part = ring_part(height_mm=5.0)
    for index in range(1, 9):
        squares, width = region_squares(part, index)
        # The region is a developable strip: its area is (arc length) x height.
        arc = part.region_area_mm2(index) / 5.0
        assert width == pytest.approx(5.0, rel=1e-9)
        assert squares == pytest.approx(arc / 5.0, rel=1e-9)


def test_actuator_exterior_split_by_the_end_block_conducts_in_parallel() -> None:
    part = load_input("linear-actuator")
    assert isinstance(part, Part)
    h = part.info["height_mm"]
    pieces = region_components(part, 1)  # exterior-0, around +X: the block cuts it in two
    assert len(pieces) == 2
    squares, width = region_squares(part, 1)
    arcs = [part.mesh.area_faces[f].sum() / h for f in pieces]
    assert width == pytest.approx(h, rel=1e-6)
    assert squares == pytest.approx(1 / sum(h / arc for arc in arcs), rel=1e-6)
    assert sum(arcs) * h == pytest.approx(part.info["exterior_area_mm2"][0], rel=1e-3)
    # The interior face is whole: one strip of the info's arc length.
    (s0, s1) = part.info["interior_s_mm"][0]
    squares_in, _ = region_squares(part, 5)
    assert squares_in == pytest.approx((s1 - s0) / h, rel=1e-3)


def test_gripper_arm_squares_match_its_arc_lengths() -> None:
    part = load_input("gripper")
    assert isinstance(part, Part)
    h = part.info["height_mm"]
    squares_in, width = region_squares(part, 3)
    assert width == pytest.approx(h, rel=1e-6)
    assert squares_in == pytest.approx(part.info["arm_inner_length_mm"] / h, rel=1e-3)


def test_measured_wall_matches_the_spec() -> None:
    part = ring_part(wall_mm=0.8)
    assert measured_wall_mm(part, 2, 6) == pytest.approx(0.8, rel=0.01)


def test_angular_span_wraps_through_zero() -> None:
    part = ring_part(gap_deg=4.0)
    start, span = angular_span_rad(part, 1, np.zeros(2))  # centred on +X
    assert np.degrees(start) == pytest.approx(315 + 2, abs=0.6)
    assert np.degrees(span) == pytest.approx(90 - 4, abs=1.2)


def test_whole_surface_mesh_has_no_pair() -> None:
    part = Part.whole_surface(trimesh.creation.box(extents=(10, 10, 2)), "slab")
    with pytest.raises(MeshError, match="interior") as info:
        pair_regions(part)
    assert "\n" not in str(info.value)
