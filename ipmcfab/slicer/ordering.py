"""Stage 5a, path order: nearest neighbour over islands, loops and lines; seam placement.

Within an island the order is fixed by role (inner loops, then the outer loop, gap fill,
infill); within each group the next path is the one whose start (or, for an open path, either
end) is nearest to where the nozzle is. Loops start at their seam: the rearmost vertex (so
seams line up into one vertical line, the choice PrusaSlicer calls "aligned/rear") or the
vertex nearest the nozzle.

Squared distances are compared rounded to :data:`DISTANCE_DECIMALS` decimals (mm^2), so that
a tie stays a tie under the 1e-13 mm noise of the geometry and the lower index wins it,
whatever the noise. A group of at most :data:`MATRIX_MAX` candidates computes all their
distances to one another at once; a bigger one (a large part's infill: hundreds of lines)
lists, for each candidate, the candidates within a radius of it (found in a grid of cells),
nearest first, takes the first one not yet printed, and computes a row of distances only
when none is left. Both give the order of the plain rule exactly (the tests compare them
with it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Polygon

from ipmcfab.slicer.paths import ExtrusionPath

__all__ = [
    "order_group",
    "order_islands",
    "place_seam",
    "DISTANCE_DECIMALS",
    "MATRIX_MAX",
    "NEAR_COUNT",
    "NEAR_SAMPLE",
]

Seam = Literal["rear", "nearest"]

#: Decimals (of mm^2) to which squared distances are rounded before they are compared.
#: assumption: 1e-9 mm^2 is far above the geometry's noise and far below any real difference.
DISTANCE_DECIMALS = 9

#: Most entry candidates (path starts and open paths' ends) of a group whose distances from
#: one another are computed at once, as a (c, c) matrix; a larger group gets, for each
#: candidate, the list of candidates near it (from a grid of cells), and a row of distances only
#: when none of those is left. assumption: measured (``benchmarks/ordering.py --sweep``,
#: synthetic infill), the two cost the same at about 200 candidates; at 100 the matrix takes
#: half the time, at 400 (growing as c^2) nearly twice as long.
MATRIX_MAX = 200

#: The near lists' radius: the median, over about NEAR_SAMPLE candidates, of the distance to
#: the NEAR_COUNT-th nearest other one. assumption: measured on trimesh's featuretype.STL
#: infill, 3 to 8 run within the noise (a larger radius makes longer lists, a smaller one more
#: rows); 4 was the fastest.
NEAR_COUNT = 4
NEAR_SAMPLE = 32


def place_seam(loop: ExtrusionPath, position: NDArray[np.float64], seam: Seam) -> ExtrusionPath:
    """Rotate a closed loop to start at its seam vertex."""
    ring = loop.points[:-1]
    if seam == "rear":
        score = ring[:, 1] - 1e-3 * ring[:, 0]
        vertex = int(np.argmax(score))
    else:
        vertex = int(np.argmin(np.sum((ring - position) ** 2, axis=1)))
    return loop.starting_at(vertex)


def _rounded(squared_mm2: float) -> float:
    """``squared_mm2`` rounded as ``np.round(x, DISTANCE_DECIMALS)`` rounds it.

    numpy scales by 1e9, rounds to the nearest integer (ties to even, as Python's ``round``)
    and scales back, each step one IEEE operation; so does this, in plain floats.
    """
    scale = 10.0**DISTANCE_DECIMALS
    scaled = squared_mm2 * scale
    if not math.isfinite(scaled):
        return scaled
    return round(scaled) / scale


def _rounded_row(
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    x: float | NDArray[np.float64],
    y: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    """Rounded squared distances (mm^2) from (x, y) to each of the points (xs, ys).

    Given columns ``x`` (c, 1) and ``y`` (c, 1), the (c, len(xs)) matrix, a row per point.
    """
    d = np.subtract(xs, x)
    dy = np.subtract(ys, y)
    np.multiply(d, d, out=d)
    np.multiply(dy, dy, out=dy)
    np.add(d, dy, out=d)
    return np.round(d, DISTANCE_DECIMALS, out=d)


def _entries(
    paths: Sequence[ExtrusionPath],
) -> tuple[NDArray[np.float64], list[int], list[int]]:
    """The entry candidates of ``paths``: their points (c, 2), each path's end candidate, each
    candidate's path.

    Candidates, in this order: every path's start (candidate i for path i), then every open
    path's end; a loop is entered at its seam, approximated for ordering by its centre. On a
    tie the lowest candidate wins, so a start beats an end and an earlier path a later one.
    ``end_of[i]`` is the candidate of path i's end, -1 for a loop.
    """
    n = len(paths)
    points = np.concatenate([p.points for p in paths], dtype=float)
    last = np.cumsum([len(p.points) for p in paths]) - 1
    first = np.empty_like(last)
    first[0] = 0
    first[1:] = last[:-1] + 1
    closed = [i for i, p in enumerate(paths) if p.closed]
    opened = np.ones(n, dtype=bool)
    opened[closed] = False
    open_paths = np.flatnonzero(opened)
    entries = np.concatenate([points[first], points[last[open_paths]]])
    for i in closed:
        entries[i] = paths[i].points[:-1].mean(axis=0)
    path_of = list(range(n)) + open_paths.tolist()
    end_of = [-1] * n
    for candidate, i in enumerate(path_of[n:], start=n):
        end_of[i] = candidate
    return entries, end_of, path_of


#: Most candidate pairs :func:`_pairs_within` gathers, per candidate, before a group gives up
#: its near lists for rows. assumption: a group's lists hold about 2 x NEAR_COUNT each; this
#: many means points heaped in a few cells, where the lists would cost more than rows (and
#: memory grows as the square of a heap's size).
PAIRS_PER_CANDIDATE_MAX = 64


def _pairs_within(
    points: NDArray[np.float64], radius: float
) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """Every pair of ``points`` (c, 2, finite) within ``radius`` of each other, and some
    farther (the points of neighbouring cells of a grid), as (i, j) index arrays: each pair
    once, in one direction, no point with itself.

    None when the pairs are too many (more than :data:`PAIRS_PER_CANDIDATE_MAX` per point).
    """
    c = len(points)
    lo = points.min(axis=0)
    # Cells at least ``radius`` wide hold every pair within it; at most 2^20 a side keep the
    # keys small (a radius near zero, from points heaped on one another, widens them).
    width = max(radius, float(np.max(points.max(axis=0) - lo)) / 2**20)
    cells = np.floor((points - lo) / width)
    ix, iy = cells[:, 0].astype(np.int64), cells[:, 1].astype(np.int64) + 1
    rows = int(iy.max()) + 2  # iy + dy stays within 0 .. rows - 1: no key wraps to a column
    key = ix * rows + iy
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    # each unordered pair of cells once: the cell itself (0), and four of its eight neighbours
    step = np.array([0, 1, rows - 1, rows, rows + 1])  # (dx, dy) (0, 1), (1, -1), (1, 0), (1, 1)
    # looked up in key order, each row of queries ascending: searchsorted starts each search
    # where the last ended
    other = (sorted_key[None, :] + step[:, None]).ravel()
    start = np.searchsorted(sorted_key, other, side="left")
    count = np.searchsorted(sorted_key, other, side="right") - start
    total = int(count.sum())
    if total > PAIRS_PER_CANDIDATE_MAX * c:
        return None
    first = np.repeat(np.tile(order, len(step)), count)
    at = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
    second = order[np.repeat(start, count) + at]
    keep = first < second
    keep[int(count[:c].sum()) :] = True  # across cells every pair is met once
    return first[keep], second[keep]


def _near_lists(entries: NDArray[np.float64]) -> tuple[list[int], list[int]] | None:
    """For each candidate, the candidates near it, nearest first: ``near[off[i]:off[i + 1]]``.

    Nearest means lowest rounded squared distance, then lowest index, as :func:`order_group`
    compares them; each list holds every candidate whose squared distance is below a bound
    common to the group, and no other, so the first live candidate of a list is the nearest
    live candidate of the whole group, and a list with none left proves nothing (the caller
    then computes the row). None when a coordinate is not finite, or the candidates are too
    many or too far apart for the sort key below.
    """
    c = len(entries)
    if not np.isfinite(entries).all():
        return None
    sample = entries[:: max(1, c // NEAR_SAMPLE)]
    to_sample = (sample[:, None, 0] - entries[None, :, 0]) ** 2
    to_sample += (sample[:, None, 1] - entries[None, :, 1]) ** 2
    k = min(NEAR_COUNT, c - 1)  # the 0th nearest of each sample is itself
    radius = float(np.median(np.sqrt(np.partition(to_sample, k, axis=1)[:, k])))
    if not radius > 0.0:
        return None
    pairs = _pairs_within(entries, radius)
    if pairs is None:
        return None
    first, second = pairs
    d = _rounded_row(entries[second, 0], entries[second, 1], entries[first, 0], entries[first, 1])
    # Every pair within ``radius`` is among the pairs (and more); a candidate left out has a
    # squared distance of at least about radius^2.
    # Kept: those at least 1e-8 relative (plus 1e-8 mm^2, ten rounding units) below, so a
    # left-out candidate's rounded distance is strictly larger than any kept one's.
    kept = d < radius * radius * (1.0 - 1e-8) - 1e-8
    first, second, d = first[kept], second[kept], d[kept]
    # Sort by (owner, rounded distance, other) through one int64 key. A rounded distance is a
    # whole number of rounding units, np.round's rint(d * 1e9) divided by 1e9: multiplied back
    # and rounded it is that whole number again, and orders as the distance does, one to one,
    # while below 2^50.
    units = np.rint(d * 10.0**DISTANCE_DECIMALS)
    span = float(units.max()) + 1.0 if len(units) else 1.0
    if span > 2**50 or c * c * span >= 2**62:
        return None
    span = int(span)
    units = units.astype(np.int64)
    units *= c
    key = np.concatenate([first * (span * c) + second, second * (span * c) + first])
    key += np.concatenate([units, units])
    key.sort()
    near = (key % c).tolist()
    off = np.searchsorted(key, np.arange(c + 1) * (span * c)).tolist()
    return near, off


def order_group(
    paths: Sequence[ExtrusionPath], position: NDArray[np.float64], seam: Seam
) -> tuple[list[ExtrusionPath], NDArray[np.float64]]:
    """Order ``paths`` greedily by nearest start from ``position`` (2,).

    Open paths may be reversed; closed ones get their seam. Returns the ordered paths and the
    position (2,) where the last one ends.
    """
    if not paths:
        return [], position
    n = len(paths)
    pos = np.asarray(position, dtype=float)
    if n == 1:
        only = paths[0]
        if only.closed:
            only = place_seam(only, pos, seam)
        else:
            px, py = pos.tolist()
            (sx, sy), (ex, ey) = only.points[0].tolist(), only.points[-1].tolist()
            to_end = _rounded((ex - px) * (ex - px) + (ey - py) * (ey - py))
            if to_end < _rounded((sx - px) * (sx - px) + (sy - py) * (sy - py)):
                only = only.reversed()
        return [only], only.end
    # After an open path the nozzle stands on its other end, itself a candidate, whose row of
    # the distance matrix (or, in a big group, whose list of near candidates) gives the next
    # choice; after a loop, or when no near candidate is left, the row is computed.
    entries, end_of, path_of = _entries(paths)
    xs, ys = entries.T.copy()
    c = len(xs)
    matrix = _rounded_row(xs, ys, xs[:, None], ys[:, None]) if c <= MATRIX_MAX else None
    lists = _near_lists(entries) if matrix is None else None
    near, off = lists if lists is not None else ([], [])
    dead = np.zeros(c)  # inf for the candidates of paths already chosen
    alive = [True] * c  # the same, as plain bools for the near lists' Python loop
    out: list[ExtrusionPath] = []
    inf = math.inf
    here = -1  # the candidate the nozzle stands on, -1 for none
    for _ in range(n):
        k = -1
        if here >= 0:
            if matrix is not None:
                k = int((matrix[here] + dead).argmin())
            elif near:
                for j in near[off[here] : off[here + 1]]:
                    if alive[j]:
                        k = j
                        break
            if k < 0:
                k = int((_rounded_row(xs, ys, xs[here], ys[here]) + dead).argmin())
        else:
            k = int((_rounded_row(xs, ys, *pos.tolist()) + dead).argmin())
        chosen = path_of[k]
        path = paths[chosen]
        other = end_of[chosen]
        dead[chosen] = inf
        alive[chosen] = False
        if other < 0:
            path = place_seam(path, pos if here < 0 else entries[here], seam)
            pos = path.end
            here = -1  # on the seam, no candidate
        else:
            dead[other] = inf
            alive[other] = False
            if k >= n:
                path = path.reversed()
                here = chosen
            else:
                here = other
        out.append(path)
    return out, out[-1].end


def order_islands(islands: Sequence[Polygon], position: NDArray[np.float64]) -> list[int]:
    """Indices of ``islands`` in nearest-neighbour order from ``position`` (2,)."""
    if len(islands) <= 1:
        return list(range(len(islands)))
    arr = np.array(islands, dtype=object)
    centre = shapely.point_on_surface(arr)
    remaining = list(range(len(islands)))
    order = []
    pos = shapely.Point(position)
    while remaining:
        d = shapely.distance(arr[remaining], pos)
        k = remaining.pop(int(np.argmin(d)))
        order.append(k)
        pos = centre[k]
    return order
