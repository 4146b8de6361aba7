"""Stage 5a, path order: nearest neighbour over islands, loops and lines; seam placement.

Within an island the order is fixed by role (inner loops, then the outer loop, gap fill,
infill); within each group the next path is the one whose start (or, for an open path, either
end) is nearest to where the nozzle is. Loops start at their seam: the rearmost vertex (so
seams line up into one vertical line, the choice PrusaSlicer calls "aligned/rear") or the
vertex nearest the nozzle.

Squared distances are compared rounded to :data:`DISTANCE_DECIMALS` decimals (mm^2), so that
a tie stays a tie under the 1e-13 mm noise of the geometry and the lower index wins it,
whatever the noise.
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

__all__ = ["order_group", "order_islands", "place_seam", "DISTANCE_DECIMALS", "MATRIX_MAX"]

Seam = Literal["rear", "nearest"]

#: Decimals (of mm^2) to which squared distances are rounded before they are compared.
#: assumption: 1e-9 mm^2 is far above the geometry's noise and far below any real difference.
DISTANCE_DECIMALS = 9

#: Most entry candidates (path starts and open paths' ends) of a group whose distances from
#: one another are computed at once, as a (c, c) matrix; a larger group gets one row of
#: distances per chosen path instead. assumption: measured, the matrix costs less than the
#: rows it saves up to about 300 candidates on this machine, and grows as c^2 beyond.
MATRIX_MAX = 256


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
    # Candidate entries, in this order: every path's start (candidate i for path i), then
    # every open path's end; a loop is entered at its seam, approximated for ordering by its
    # centre. On a tie the lowest candidate wins, so a start beats an end and an earlier path
    # a later one. After an open path the nozzle stands on its other end, itself a candidate,
    # whose row of the distance matrix gives the next choice.
    starts: list[list[float]] = []
    ends: list[list[float]] = []
    end_of = [-1] * n  # candidate index of each path's end, -1 for a loop
    path_of = list(range(n))  # path of each candidate
    for i, p in enumerate(paths):
        pts = p.points
        if p.closed:
            starts.append(pts[:-1].mean(axis=0).tolist())
        else:
            starts.append(pts[0].tolist())
            end_of[i] = n + len(ends)
            ends.append(pts[-1].tolist())
            path_of.append(i)
    xs, ys = np.array(starts + ends).T.copy()
    matrix = _rounded_row(xs, ys, xs[:, None], ys[:, None]) if len(xs) <= MATRIX_MAX else None
    dead = np.zeros(len(xs))  # inf for the candidates of paths already chosen
    row = _rounded_row(xs, ys, *pos.tolist())
    out: list[ExtrusionPath] = []
    inf = math.inf
    for _ in range(n):
        k = int((row + dead).argmin())
        chosen = path_of[k]
        path = paths[chosen]
        other = end_of[chosen]
        dead[chosen] = inf
        if other < 0:
            path = place_seam(path, pos, seam)
            here = -1  # on the seam, no candidate
        else:
            dead[other] = inf
            if k >= n:
                path = path.reversed()
                here = chosen
            else:
                here = other
        out.append(path)
        pos = path.end
        if here >= 0 and matrix is not None:
            row = matrix[here]
        else:
            row = _rounded_row(xs, ys, *pos.tolist())
    return out, pos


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
