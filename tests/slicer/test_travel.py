"""Travel goes around holes, and is lifted only when it must leave the part."""

from __future__ import annotations

import numpy as np
import shapely

from ipmcfab.slicer.travel import GrownHoles, TravelPlanner


def test_travel_across_a_hole_goes_around_it() -> None:
    ring = (
        shapely.Point(0, 0)
        .buffer(10, quad_segs=32)
        .difference(shapely.Point(0, 0).buffer(6, quad_segs=32))
    )
    planner = TravelPlanner((ring,), 0.225, avoid=True)
    ((points,), (hop,)) = planner.routes(np.array([[-8.0, 0.0]]), np.array([[8.0, 0.0]]))
    assert not hop
    line = shapely.LineString(points)
    assert ring.buffer(1e-6).covers(line)
    assert not line.intersects(shapely.Point(0, 0).buffer(5.99))
    assert line.length < np.pi * 8 + 2  # the short way round, not a full loop


def test_direct_travel_inside_the_island_is_straight() -> None:
    planner = TravelPlanner((shapely.box(0, 0, 10, 10),), 0.225, avoid=True)
    ((points,), (hop,)) = planner.routes(np.array([[1.0, 1.0]]), np.array([[9.0, 9.0]]))
    assert len(points) == 2 and not hop


def test_travel_between_islands_is_lifted() -> None:
    planner = TravelPlanner((shapely.box(0, 0, 1, 1), shapely.box(5, 0, 6, 1)), 0.225, avoid=True)
    (_, (hop,)) = planner.routes(np.array([[0.5, 0.5]]), np.array([[5.5, 0.5]]))
    assert hop


def test_without_avoidance_every_travel_is_straight() -> None:
    ring = shapely.box(0, 0, 10, 10).difference(shapely.box(3, 3, 7, 7))
    planner = TravelPlanner((ring,), 0.225, avoid=False)
    ((points,), (hop,)) = planner.routes(np.array([[1.0, 5.0]]), np.array([[9.0, 5.0]]))
    assert len(points) == 2 and not hop


# --- The lazy planner against a plain reference ------------------------------------------------


class _ReferencePlanner:
    """Every island grown and every hole ring built up front, every move tested against them."""

    def __init__(self, islands: tuple[shapely.Polygon, ...], clearance_mm: float) -> None:
        self.islands = islands
        self.allowed = [shapely.buffer(p, 1e-3 + clearance_mm * 0.05) for p in islands]
        self.rings = [
            [shapely.buffer(shapely.Polygon(r), clearance_mm).exterior for r in p.interiors]
            for p in islands
        ]

    def routes(self, starts: np.ndarray, ends: np.ndarray) -> list[tuple[np.ndarray, bool]]:
        out = []
        for a, b in zip(starts, ends, strict=True):
            direct = np.array([a, b])
            line = shapely.LineString(direct)
            ia = next((i for i, s in enumerate(self.allowed) if s.covers(shapely.Point(a))), -1)
            ib = next((i for i, s in enumerate(self.allowed) if s.covers(shapely.Point(b))), -1)
            if np.hypot(*(b - a)) < 1e-6 or (ia == ib >= 0 and self.allowed[ia].covers(line)):
                out.append((direct, False))
            elif ia < 0 or ia != ib:
                out.append((direct, True))
            else:
                detour = self.around(line, ia)
                fine = detour is not None and self.allowed[ia].covers(shapely.LineString(detour))
                out.append((detour, False) if fine and detour is not None else (direct, True))
        return out

    def around(self, line: shapely.LineString, island: int) -> np.ndarray | None:
        pts = [np.asarray(line.coords[0])]
        crossed = [r for r in self.rings[island] if shapely.Polygon(r).intersects(line)]
        crossed.sort(key=lambda r: _first_hit(line, r))
        for ring in crossed:
            cuts = shapely.get_coordinates(line.intersection(ring))
            if len(cuts) < 2:
                continue
            along = [line.project(shapely.Point(c)) for c in cuts]
            p, q = cuts[int(np.argmin(along))], cuts[int(np.argmax(along))]
            s, t = ring.project(shapely.Point(p)), ring.project(shapely.Point(q))
            fwd = (t - s) % ring.length
            if fwd <= ring.length / 2:
                arc = _arc(ring, s, fwd)
            else:
                arc = _arc(ring, t, ring.length - fwd)[::-1]
            pts.extend([p, *arc, q])
        pts.append(np.asarray(line.coords[-1]))
        return None if len(pts) == 2 else np.array(pts)


def _first_hit(line: shapely.LineString, ring: shapely.LinearRing) -> float:
    cuts = shapely.get_coordinates(line.intersection(ring))
    return float(min(line.project(shapely.Point(c)) for c in cuts)) if len(cuts) else 0.0


def _arc(ring: shapely.LinearRing, start: float, length: float) -> list[np.ndarray]:
    coords = np.asarray(ring.coords)
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(coords, axis=0).T))])
    marks = (cum[:-1] - start) % cum[-1]
    inside = np.nonzero(marks < length)[0]
    return [coords[i] for i in inside[np.argsort(marks[inside])]]


def _layout(rng: np.random.Generator) -> tuple[shapely.Polygon, ...]:
    """A plate with holes, an island in one hole, and neighbours at gaps around the margin."""
    plate = shapely.box(0, 0, 20, 12)
    holes = [shapely.Point(5, 6).buffer(2.5, quad_segs=8), shapely.box(11, 3, 13, 9)]
    islands = [plate.difference(shapely.union_all(holes))]
    islands.append(shapely.Point(5, 6).buffer(1.0, quad_segs=8))  # inside the round hole
    # 2 x margin is 0.0245 mm at 0.225 mm clearance: neighbours nearer, at and beyond it
    for gap in rng.choice([0.0, 0.005, 0.0245, 0.03, 0.5], 2):
        x = 20 + gap
        islands.append(shapely.box(x, float(rng.uniform(0, 6)), x + 3, 12))
    order = rng.permutation(len(islands))
    return tuple(islands[i] for i in order)


def test_planner_matches_the_reference_on_holes_edges_and_neighbours() -> None:
    rng = np.random.default_rng(15)
    kinds = {"straight": 0, "detour": 0, "hop": 0}
    shared = GrownHoles()
    for trial in range(30):
        islands = _layout(rng)
        if trial % 5 == 0:  # the plate alone
            islands = tuple(p for p in islands if len(p.interiors) == 2)
        corners = shapely.get_coordinates(np.array(islands, dtype=object))
        n = 60
        pick = rng.integers(0, len(corners), n)  # a third of the ends on an island's edge
        pts = rng.uniform([-1, -1], [24, 13], (n, 2))
        pts[::3] = corners[pick[::3]]
        starts, ends = pts[:-1], pts[1:].copy()
        ends[::2] = starts[::2] + rng.normal(0, 2.0, (len(starts[::2]), 2))  # short moves
        got = TravelPlanner(islands, 0.225, avoid=True).routes(starts, ends)
        # the holes grown for earlier layers (the same plate, every trial) serve this one
        again = TravelPlanner(islands, 0.225, avoid=True, holes=shared).routes(starts, ends)
        want = _ReferencePlanner(islands, 0.225).routes(starts, ends)
        for g, g_hop, a, (points, hop) in zip(*got, again.points, want, strict=True):
            assert g_hop == hop and g.shape == points.shape and g.tobytes() == points.tobytes()
            assert a.tobytes() == g.tobytes()
            kinds["hop" if hop else "detour" if len(points) > 2 else "straight"] += 1
    assert min(kinds.values()) > 20, kinds  # every kind of move occurs
    assert len(shared._grown) == 2  # the plate's two holes, grown once for all the trials
