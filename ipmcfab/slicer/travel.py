"""Stage 5b, travel: move between paths without crossing an unprinted hole.

A straight move that stays over the island is taken as is. One that would cross a hole goes
around it: to where the straight line meets the hole's boundary (grown by a clearance), along
that boundary the shorter way, and on. A move that still leaves the island (between islands,
or around a hole too close to the edge) is made lifted by ``z_hop_mm`` instead.

"Over the island" means within the island grown by a small margin (``allowed``). Growing an
island takes longer than the tests it serves, so nothing is grown until a move needs it: a
move that the island itself covers is covered by the grown island too, and when no other
island comes within twice the margin, its ends lie over no other island, so it is taken
straight without the grown one (this holds for valid polygons, which is what slicing makes:
a positive buffer of one contains it). Only the rest (the first move of a layer, moves that
graze an edge or cross a hole) are tested as described, against islands grown on first use.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Polygon

__all__ = ["TravelPlanner", "Routes", "GrownHoles"]


class Routes(NamedTuple):
    """Planned travels: ``points[i]`` (k, 2), travel i from its start to its end (mm);
    ``hops[i]`` when it is made lifted (then it is the straight line)."""

    points: tuple[NDArray[np.float64], ...]
    hops: tuple[bool, ...]


class GrownHoles:
    """Holes grown by a clearance for detours, kept for the layers of one slice.

    Layers whose islands differ often share holes to the last bit (slicing rounds them), and
    growing and preparing a hole costs more than recognising it by its WKB. Measured on
    featuretype.STL: 76 of 859 holes needed growing; its islands rarely repeat in the layers
    still to order (a repeated layer reuses its whole order), so islands are not kept.
    """

    def __init__(self) -> None:
        self._grown: dict[tuple[float, bytes], _Hole] = {}

    def get(self, interior: shapely.LinearRing, clearance_mm: float) -> _Hole:
        """``interior`` (a hole's ring) grown by ``clearance_mm``, its ring prepared."""
        key = (clearance_mm, shapely.to_wkb(interior))
        if key not in self._grown:
            ring = shapely.buffer(Polygon(interior), clearance_mm).exterior
            area = Polygon(ring)
            shapely.prepare(area)
            coords = np.asarray(ring.coords)
            seg = np.hypot(*np.diff(coords, axis=0).T)
            along = np.concatenate([[0.0], np.cumsum(seg)])
            self._grown[key] = _Hole(ring, area, coords, along, ring.length)
        return self._grown[key]


class TravelPlanner:
    """Plans travel within one layer whose islands are ``islands`` (mm).

    clearance_mm : how far from a hole's edge the detour runs.
    holes : the holes grown for the layers planned before (default: none).
    """

    def __init__(
        self,
        islands: tuple[Polygon, ...],
        clearance_mm: float,
        avoid: bool,
        holes: GrownHoles | None = None,
    ) -> None:
        self._grown = holes or GrownHoles()
        self._avoid = avoid
        self._clearance = clearance_mm
        self._islands = islands
        #: how far (mm) each island is grown into the area a travel may cross
        self._margin = 1e-3 + clearance_mm * 0.05
        self._allowed: dict[int, Polygon] = {}
        self._holes: dict[tuple[int, int], _Hole] = {}
        self._hole_boxes: dict[int, NDArray[np.float64]] = {}
        self._prepared: dict[int, Polygon] = {}
        self._bounds: NDArray[np.float64] | None = None
        self._clear: NDArray[np.bool_] | None = None

    def _allowed_area(self, island: int) -> Polygon:
        """The island grown by the margin, prepared (built on first use)."""
        if island not in self._allowed:
            area = shapely.buffer(self._islands[island], self._margin)
            shapely.prepare(area)
            self._allowed[island] = area
        return self._allowed[island]

    def _hole_bounds(self, island: int) -> NDArray[np.float64]:
        """(k, 4) bounds of the island's holes grown by the clearance: a line outside a hole's
        box cannot meet the grown hole (built on first use)."""
        if island not in self._hole_boxes:
            rings = np.array(self._islands[island].interiors, dtype=object)
            box = shapely.bounds(rings).reshape(-1, 4)
            c = self._clearance + 1e-9  # beyond any rounding of the grown ring
            self._hole_boxes[island] = box + np.array([-c, -c, c, c])
        return self._hole_boxes[island]

    def _hole(self, island: int, k: int) -> _Hole:
        """Hole ``k`` of the island grown by the clearance (built on first use)."""
        key = (island, k)
        if key not in self._holes:
            self._holes[key] = self._grown.get(self._islands[island].interiors[k], self._clearance)
        return self._holes[key]

    def _island_prepared(self, island: int) -> Polygon:
        """A prepared copy of the island (the caller's geometry is left as it is)."""
        if island not in self._prepared:
            copy = shapely.transform(self._islands[island], lambda xy: xy)
            shapely.prepare(copy)
            self._prepared[island] = copy
        return self._prepared[island]

    def _layout(self) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Each island's bounds (m, 4) and whether no lower-numbered island comes within twice
        the margin of it (so that no point of it lies in a lower island's allowed area)."""
        if self._bounds is None or self._clear is None:
            bounds = shapely.bounds(np.array(self._islands, dtype=object))
            m = len(bounds)
            if m == 1:
                self._bounds, self._clear = bounds, np.ones(1, dtype=bool)
                return self._bounds, self._clear
            reach = 2 * self._margin
            near = (
                (bounds[:, None, 0] - reach <= bounds[None, :, 2])
                & (bounds[None, :, 0] - reach <= bounds[:, None, 2])
                & (bounds[:, None, 1] - reach <= bounds[None, :, 3])
                & (bounds[None, :, 1] - reach <= bounds[:, None, 3])
            )
            lower, upper = np.nonzero(np.triu(near, k=1))  # pairs i < j, boxes within reach
            clear = np.ones(m, dtype=bool)
            if len(lower):
                gap = shapely.distance(
                    np.array(self._islands, dtype=object)[lower],
                    np.array(self._islands, dtype=object)[upper],
                )
                clear[upper[gap <= reach]] = False
            self._bounds, self._clear = bounds, clear
        return self._bounds, self._clear

    def routes(self, starts: NDArray[np.float64], ends: NDArray[np.float64]) -> Routes:
        """Plan the travels from ``starts`` (n, 2) to ``ends`` (n, 2), all at once."""
        n = len(starts)
        direct = np.stack([starts, ends], axis=1)
        if n == 0:
            return Routes((), ())
        if not self._avoid or not self._islands:
            return Routes(tuple(direct), (False,) * n)
        lines = shapely.linestrings(direct)
        ok = np.hypot(*(ends - starts).T) < 1e-6
        if len(self._islands) == 1:  # clear of any other; a box test would save nothing
            todo = ~ok
            ok[todo] = shapely.covers(self._island_prepared(0), lines[todo])
        else:
            bounds, clear = self._layout()
            lo, hi = np.minimum(starts, ends), np.maximum(starts, ends)
            for j in np.nonzero(clear)[0]:
                box = bounds[j]
                inside = ~ok & np.all(lo >= box[:2], axis=1) & np.all(hi <= box[2:], axis=1)
                if inside.any():
                    ok[inside] = shapely.covers(self._island_prepared(int(j)), lines[inside])
        rest = np.nonzero(~ok)[0]
        if len(rest) == 0:
            return Routes(tuple(direct), (False,) * n)
        bounds, _ = self._layout()
        ia = np.full(n, -1)
        ib = np.full(n, -1)
        self._locate(starts, rest, bounds, ia)
        self._locate(ends, rest, bounds, ib)
        for i in range(len(self._islands)):
            mine = rest[(ia[rest] == i) & (ib[rest] == i)]
            if len(mine):
                ok[mine] = shapely.covers(self._allowed_area(i), lines[mine])
        points = list(direct)
        hops = [False] * n
        for k in rest[~ok[rest]].tolist():
            if ia[k] < 0 or ia[k] != ib[k]:
                hops[k] = True
                continue
            detour = self._around_holes(lines[k], int(ia[k]))
            if detour is not None and self._allowed_area(int(ia[k])).covers(LineString(detour)):
                points[k] = detour
            else:
                hops[k] = True
        return Routes(tuple(points), tuple(hops))

    def _locate(
        self,
        points: NDArray[np.float64],
        which: NDArray[np.intp],
        bounds: NDArray[np.float64],
        found: NDArray[np.int_],
    ) -> None:
        """Set ``found[k]`` for each k in ``which`` to the lowest island whose allowed area
        covers ``points[k]`` (left at -1 for none). An island's allowed area lies within its
        bounds grown by the margin, so only the points within those are tested against it."""
        reach = 2 * self._margin
        xy = points[which]
        for i in range(len(self._islands) - 1, -1, -1):
            box = bounds[i]
            near = (
                (xy[:, 0] >= box[0] - reach)
                & (xy[:, 0] <= box[2] + reach)
                & (xy[:, 1] >= box[1] - reach)
                & (xy[:, 1] <= box[3] + reach)
            )
            if near.any():
                sel = which[near]
                hit = shapely.covers(self._allowed_area(i), shapely.points(points[sel]))
                found[sel[hit]] = i

    def _around_holes(self, line: LineString, island: int) -> NDArray[np.float64] | None:
        ends = shapely.get_coordinates(line)
        crossed = []
        lo, hi = ends.min(axis=0), ends.max(axis=0)
        box = self._hole_bounds(island)
        near = (
            (box[:, 0] <= hi[0])
            & (box[:, 2] >= lo[0])
            & (box[:, 1] <= hi[1])
            & (box[:, 3] >= lo[1])
        )
        for k in np.flatnonzero(near).tolist():
            hole = self._hole(island, k)
            if hole.area.intersects(line):
                cuts = shapely.get_coordinates(line.intersection(hole.ring))
                along = shapely.line_locate_point(line, shapely.points(cuts))
                first = float(along.min()) if len(cuts) else 0.0
                crossed.append((first, hole, cuts, along))
        crossed.sort(key=lambda c: c[0])  # in the order the line meets them
        pts = [ends[0]]
        for _, hole, cuts, along in crossed:
            if len(cuts) < 2:
                continue
            p, q = cuts[np.argmin(along)], cuts[np.argmax(along)]
            s, t = shapely.line_locate_point(hole.ring, shapely.points([p, q])).tolist()
            d_fwd = (t - s) % hole.length
            if d_fwd <= hole.length / 2:
                arc = _arc(hole, s, d_fwd)
            else:
                arc = _arc(hole, t, hole.length - d_fwd)[::-1]
            pts.extend([p, *arc, q])
        pts.append(ends[-1])
        if len(pts) == 2:
            return None
        return np.array(pts)


class _Hole(NamedTuple):
    """A hole grown by the clearance: its boundary ``ring`` and prepared ``area``, the ring's
    vertices ``coords`` (k, 2) (the first repeated last), the distance ``along`` (k,) the ring
    to each (mm) and its ``length`` (mm)."""

    ring: shapely.LinearRing
    area: Polygon
    coords: NDArray[np.float64]
    along: NDArray[np.float64]
    length: float


def _arc(hole: _Hole, start: float, length: float) -> list[NDArray[np.float64]]:
    """Vertices of the hole's ring from distance ``start`` going ``length`` along it
    (wrapping)."""
    marks = (hole.along[:-1] - start) % hole.along[-1]
    inside = np.nonzero(marks < length)[0]
    order = inside[np.argsort(marks[inside])]
    return list(hole.coords[order])
