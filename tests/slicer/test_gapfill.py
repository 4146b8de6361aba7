"""Gap fill: one bead of the wall's own width along its middle."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from ipmcfab.slicer.gapfill import gap_fill_paths, uncovered


def test_strip_gets_one_bead_of_its_width_along_the_middle() -> None:
    strip = shapely.box(0, 0, 20, 0.7)
    paths = gap_fill_paths(strip, 0.1, 0.9, 0.1)
    assert len(paths) == 1
    bead = paths[0]
    long = bead.lengths_mm > 0.05
    assert np.allclose(bead.points[:, 1][1:-1], 0.35, atol=0.01)
    assert np.median(bead.widths[long]) == pytest.approx(0.7, abs=0.01)
    # spurs pruned: the middle line stops one radius from each end, then reaches half a
    # radius further to fill the end
    assert bead.lengths_mm.sum() == pytest.approx(20 - 0.35, abs=0.15)


def test_tube_wall_gets_one_closed_bead() -> None:
    ring = (
        shapely.Point(0, 0)
        .buffer(5.675, quad_segs=64)
        .difference(shapely.Point(0, 0).buffer(5.0, quad_segs=64))
    )
    paths = gap_fill_paths(ring, 0.1, 0.9, 0.1)
    main = max(paths, key=lambda p: p.lengths_mm.sum())
    assert main.closed
    assert np.median(main.widths) == pytest.approx(0.675, abs=0.01)
    radius = np.hypot(*main.points.T)
    assert np.allclose(radius, 5.3375, atol=0.01)


def test_narrow_slivers_are_not_gaps() -> None:
    island = shapely.box(0, 0, 10, 10)
    covered = shapely.box(0.04, 0, 10, 10)  # 0.04 mm sliver left
    assert uncovered(island, covered, 0.1).area == pytest.approx(0.0, abs=1e-9)
    covered = shapely.box(0.5, 0, 10, 10)
    assert uncovered(island, covered, 0.1).area == pytest.approx(5.0, rel=1e-6)
