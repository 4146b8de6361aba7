"""Layer heights and mesh sections against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import trimesh
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.errors import SliceError
from ipmcfab.slicer.layers import (
    COLLINEAR_MM,
    _without_collinear,
    contours_to_geometry,
    layer_tops_mm,
    slice_layers,
)


@given(st.floats(0.5, 30), st.sampled_from([0.05, 0.1, 0.15, 0.2, 0.3]), st.floats(0.1, 0.3))
def test_layers_end_at_the_top_and_never_exceed_the_height(
    height: float, layer: float, first: float
) -> None:
    tops, heights = layer_tops_mm(height, layer, first)
    assert tops[-1] == pytest.approx(height, abs=1e-9) or len(tops) == 1
    assert np.allclose(np.cumsum(heights), tops)
    if len(tops) > 1:
        assert heights[0] == first
        assert heights[1:].max() <= layer + 1e-12
        # as few layers as keep each at most `layer`
        assert len(heights) - 1 == math.ceil((height - first) / layer - 1e-6)


def test_too_short_part_is_an_error() -> None:
    with pytest.raises(SliceError, match="nothing to print"):
        layer_tops_mm(0.02, 0.1, 0.1)


def test_tube_sections_have_their_hole() -> None:
    tube = trimesh.creation.annulus(r_min=4.0, r_max=5.0, height=2.0, sections=256)
    tube.apply_translation([0, 0, 1.0])
    layers = slice_layers(tube, 0.2, 0.2)
    assert len(layers) == 10
    expected = 0.5 * 256 * math.sin(2 * math.pi / 256) * (5.0**2 - 4.0**2)  # polygon annulus
    for section in layers.sections:
        assert section.area == pytest.approx(expected, rel=1e-4)
        assert len(section.interiors) == 1
    assert np.allclose(layers.mid_z_mm, np.arange(10) * 0.2 + 0.1)


def test_island_inside_a_hole_is_kept() -> None:
    outer = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    hole = np.array([[2, 2], [2, 8], [8, 8], [8, 2]], float)  # clockwise
    island = np.array([[4, 4], [6, 4], [6, 6], [4, 6]], float)
    geometry = contours_to_geometry([outer, hole, island])
    assert geometry.area == pytest.approx(100 - 36 + 4)
    assert len(shapely.get_parts(geometry)) == 2


def test_dropping_collinear_vertices_keeps_every_section() -> None:
    # A sliver 5e-6 mm thick: simplified without keeping topology it would vanish, and the
    # layer with it; the fallback keeps it.
    sliver = shapely.Polygon([(0, 0), (10, 0), (5, 5e-6)])
    assert shapely.simplify(sliver, COLLINEAR_MM, preserve_topology=False).is_empty
    square = shapely.Polygon([(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)])  # (1, 0) is collinear
    kept, plain = _without_collinear([sliver, square])
    assert not kept.is_empty and kept.area == pytest.approx(sliver.area, rel=1e-9)
    assert plain.is_valid and shapely.get_num_coordinates(plain) == 5
    assert plain.area == pytest.approx(4.0, rel=1e-12)


def test_a_prisms_sections_are_identical_to_the_last_bit() -> None:
    # An irregular outline: its side walls are triangles whose diagonal edges cross each
    # height at a new point, and manifold3d's cuts carry ~1e-14 mm of noise from height to
    # height. Identical sections let the toolpath stage plan and order each layer once.
    angles = np.linspace(0, 2 * math.pi, 23, endpoint=False)
    radii = 5 + 1.7 * np.sin(3 * angles) + 0.3 * np.cos(7 * angles)
    outline = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    prism = trimesh.creation.extrude_polygon(outline.buffer(0), 3.0)
    layers = slice_layers(prism, 0.1, 0.1)
    first = layers.sections[0]
    assert first.area == pytest.approx(outline.area, rel=1e-6)  # float32 vertices
    assert all(shapely.equals_exact(first, s, tolerance=0.0) for s in layers.sections)
