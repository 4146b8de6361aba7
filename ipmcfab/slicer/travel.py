"""Stage 5b, travel: move between paths without crossing an unprinted hole.

A straight move that stays over the island is taken as is. One that would cross a hole goes
around it: to where the straight line meets the hole's boundary (grown by a clearance), along
that boundary the shorter way, and on. A move that still leaves the island (between islands,
or around a hole too close to the edge) is made lifted by ``z_hop_mm`` instead.

"Over the island" means within the island grown by a small margin (``allowed``). Growing an
island takes longer than the tests it serves, so nothing is grown until a move needs it: a
move that the island itself covers is covered by the grown island too, and when no other
island comes within twice the margin, its ends lie over no other island, so it is taken
straight without the grown one. Only the rest (the first move of a layer, moves that graze
an edge or cross a hole) are tested as described, against islands grown on first use.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Polygon

__all__ = ["TravelPlanner", "Route"]


class Route(NamedTuple):
    """A travel: ``points`` (k, 2) from start to end (mm); ``hop`` when made lifted."""

    points: NDArray[np.float64]
    hop: bool


class TravelPlanner:
    """Plans travel within one layer whose islands are ``islands`` (mm).

    clearance_mm : how far from a hole's edge the detour runs.
    """

    def __init__(self, islands: tuple[Polygon, ...], clearance_mm: float, avoid: bool) -> None:
        self._avoid = avoid
        self._clearance = clearance_mm
        self._islands = islands
        #: how far (mm) each island is grown into the area a travel may cross
        self._margin = 1e-3 + clearance_mm * 0.05
        self._allowed: dict[int, Polygon] = {}
        self._holes: dict[int, tuple[list[shapely.LinearRing], list[Polygon]]] = {}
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

    def _hole_rings(self, island: int) -> tuple[list[shapely.LinearRing], list[Polygon]]:
        """The island's holes grown by the clearance: boundaries and prepared areas."""
        if island not in self._holes:
            rings = [
                shapely.buffer(Polygon(r), self._clearance).exterior
                for r in self._islands[island].interiors
            ]
            areas = [Polygon(r) for r in rings]
            shapely.prepare(areas)
            self._holes[island] = (rings, areas)
        return self._holes[island]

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

    def routes(self, starts: NDArray[np.float64], ends: NDArray[np.float64]) -> list[Route]:
        """Plan the travels from ``starts`` (n, 2) to ``ends`` (n, 2), all at once."""
        n = len(starts)
        direct = np.stack([starts, ends], axis=1)
        if n == 0:
            return []
        if not self._avoid or not self._islands:
            return [Route(d, False) for d in direct]
        bounds, clear = self._layout()
        lines = shapely.linestrings(direct)
        ok = np.hypot(*(ends - starts).T) < 1e-6
        lo, hi = np.minimum(starts, ends), np.maximum(starts, ends)
        for j in np.nonzero(clear)[0]:
            box = bounds[j]
            inside = (
                ~ok
                & (lo[:, 0] >= box[0])
                & (lo[:, 1] >= box[1])
                & (hi[:, 0] <= box[2])
                & (hi[:, 1] <= box[3])
            )
            if inside.any():
                ok[inside] = shapely.covers(self._island_prepared(int(j)), lines[inside])
        rest = np.nonzero(~ok)[0]
        ia = np.full(n, -1)
        ib = np.full(n, -1)
        if len(rest):
            self._locate(starts, rest, bounds, ia)
            self._locate(ends, rest, bounds, ib)
            for i in range(len(self._islands)):
                mine = rest[(ia[rest] == i) & (ib[rest] == i)]
                if len(mine):
                    ok[mine] = shapely.covers(self._allowed_area(i), lines[mine])
        if ok.all():
            return [Route(d, False) for d in direct]
        out = []
        for k, covered in enumerate(ok.tolist()):
            if covered:
                out.append(Route(direct[k], False))
            elif ia[k] < 0 or ia[k] != ib[k]:
                out.append(Route(direct[k], True))
            else:
                detour = self._around_holes(lines[k], int(ia[k]))
                fine = detour is not None and self._allowed_area(int(ia[k])).covers(
                    LineString(detour)
                )
                out.append(
                    Route(detour, False) if fine and detour is not None else Route(direct[k], True)
                )
        return out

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
        pts = [np.asarray(line.coords[0])]
        rings, areas = self._hole_rings(island)
        crossed = [r for r, a in zip(rings, areas, strict=True) if a.intersects(line)]
        crossed.sort(key=lambda r: _first_hit(line, r))  # in the order the line meets them
        for ring in crossed:
            hit = line.intersection(ring)
            cuts = shapely.get_coordinates(hit)
            if len(cuts) < 2:
                continue
            along = np.array([line.project(shapely.Point(c)) for c in cuts])
            p, q = cuts[np.argmin(along)], cuts[np.argmax(along)]
            s, t = ring.project(shapely.Point(p)), ring.project(shapely.Point(q))
            length = ring.length
            d_fwd = (t - s) % length
            if d_fwd <= length / 2:
                arc = _arc(ring, s, d_fwd)
            else:
                arc = _arc(ring, t, length - d_fwd)[::-1]
            pts.extend([p, *arc, q])
        pts.append(np.asarray(line.coords[-1]))
        if len(pts) == 2:
            return None
        return np.array(pts)


def _first_hit(line: LineString, ring: shapely.LinearRing) -> float:
    """Distance along ``line`` of its first crossing with ``ring`` (0 if none)."""
    cuts = shapely.get_coordinates(line.intersection(ring))
    if len(cuts) == 0:
        return 0.0
    return float(min(line.project(shapely.Point(c)) for c in cuts))


def _arc(ring: shapely.LinearRing, start: float, length: float) -> list[NDArray[np.float64]]:
    """Vertices of ``ring`` from distance ``start`` going ``length`` along it (wrapping)."""
    coords = np.asarray(ring.coords)
    seg = np.hypot(*np.diff(coords, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = cum[-1]
    marks = (cum[:-1] - start) % total
    inside = np.nonzero(marks < length)[0]
    order = inside[np.argsort(marks[inside])]
    return [coords[i] for i in order]
