"""Stage 5a, path order: nearest neighbour over islands, loops and lines; seam placement.

Within an island the order is fixed by role (inner loops, then the outer loop, gap fill,
infill); within each group the next path is the one whose start (or, for an open path, either
end) is nearest to where the nozzle is. Loops start at their seam: the rearmost vertex (so
seams line up into one vertical line, the choice PrusaSlicer calls "aligned/rear") or the
vertex nearest the nozzle.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Polygon

from ipmcfab.slicer.paths import ExtrusionPath

__all__ = ["order_group", "order_islands", "place_seam"]

Seam = Literal["rear", "nearest"]


def place_seam(loop: ExtrusionPath, position: NDArray[np.float64], seam: Seam) -> ExtrusionPath:
    """Rotate a closed loop to start at its seam vertex."""
    ring = loop.points[:-1]
    if seam == "rear":
        score = ring[:, 1] - 1e-3 * ring[:, 0]
        vertex = int(np.argmax(score))
    else:
        vertex = int(np.argmin(np.sum((ring - position) ** 2, axis=1)))
    return loop.starting_at(vertex)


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
    closed = np.array([p.closed for p in paths])
    starts = np.array([p.start for p in paths])
    ends = np.array([p.end for p in paths])
    # A loop is reached at its seam; approximate that by its nearest vertex for ordering.
    centres = np.array([p.points[:-1].mean(axis=0) if p.closed else p.start for p in paths])
    starts = np.where(closed[:, None], centres, starts)
    ends = np.where(closed[:, None], centres, ends)
    remaining = np.ones(n, dtype=bool)
    out: list[ExtrusionPath] = []
    pos = np.asarray(position, dtype=float)
    for _ in range(n):
        d_start = np.sum((starts - pos) ** 2, axis=1)
        d_end = np.where(closed, np.inf, np.sum((ends - pos) ** 2, axis=1))
        d_start[~remaining] = np.inf
        d_end[~remaining] = np.inf
        i_s, i_e = int(np.argmin(d_start)), int(np.argmin(d_end))
        if d_end[i_e] < d_start[i_s]:
            chosen, path = i_e, paths[i_e].reversed()
        else:
            chosen, path = i_s, paths[i_s]
            if path.closed:
                path = place_seam(path, pos, seam)
        remaining[chosen] = False
        out.append(path)
        pos = path.end
    return out, pos


def order_islands(islands: Sequence[Polygon], position: NDArray[np.float64]) -> list[int]:
    """Indices of ``islands`` in nearest-neighbour order from ``position`` (2,)."""
    if not islands:
        return []
    arr = np.array(islands, dtype=object)
    centre = shapely.points(np.array([p.representative_point().coords[0] for p in islands]))
    remaining = list(range(len(islands)))
    order = []
    pos = shapely.Point(position)
    while remaining:
        d = shapely.distance(arr[remaining], pos)
        k = remaining.pop(int(np.argmin(d)))
        order.append(k)
        pos = centre[k]
    return order
