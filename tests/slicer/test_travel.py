"""Travel goes around holes, and is lifted only when it must leave the part."""

from __future__ import annotations

import numpy as np
import shapely

from ipmcfab.slicer.travel import TravelPlanner


def test_travel_across_a_hole_goes_around_it() -> None:
    ring = (
        shapely.Point(0, 0)
        .buffer(10, quad_segs=32)
        .difference(shapely.Point(0, 0).buffer(6, quad_segs=32))
    )
    planner = TravelPlanner((ring,), 0.225, avoid=True)
    (route,) = planner.routes(np.array([[-8.0, 0.0]]), np.array([[8.0, 0.0]]))
    assert not route.hop
    line = shapely.LineString(route.points)
    assert ring.buffer(1e-6).covers(line)
    assert not line.intersects(shapely.Point(0, 0).buffer(5.99))
    assert line.length < np.pi * 8 + 2  # the short way round, not a full loop


def test_direct_travel_inside_the_island_is_straight() -> None:
    planner = TravelPlanner((shapely.box(0, 0, 10, 10),), 0.225, avoid=True)
    (route,) = planner.routes(np.array([[1.0, 1.0]]), np.array([[9.0, 9.0]]))
    assert len(route.points) == 2 and not route.hop


def test_travel_between_islands_is_lifted() -> None:
    planner = TravelPlanner((shapely.box(0, 0, 1, 1), shapely.box(5, 0, 6, 1)), 0.225, avoid=True)
    (route,) = planner.routes(np.array([[0.5, 0.5]]), np.array([[5.5, 0.5]]))
    assert route.hop


def test_without_avoidance_every_travel_is_straight() -> None:
    ring = shapely.box(0, 0, 10, 10).difference(shapely.box(3, 3, 7, 7))
    planner = TravelPlanner((ring,), 0.225, avoid=False)
    (route,) = planner.routes(np.array([[1.0, 5.0]]), np.array([[9.0, 5.0]]))
    assert len(route.points) == 2 and not route.hop
