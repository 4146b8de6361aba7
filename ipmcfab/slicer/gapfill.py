"""Gap fill: a bead of the local width along the middle of whatever loops and infill leave.

The middle (medial axis) of a gap is approximated by the Voronoi edges of points sampled
densely on its boundary that lie inside it; the bead width at a point is twice its distance
to the boundary. This fills thin walls (a tube wall of 1.5 widths gets one 1.5-width bead)
and the slivers between loops and infill.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.spatial import Voronoi, cKDTree
from shapely.geometry.base import BaseGeometry

from ipmcfab.slicer.paths import ExtrusionPath

__all__ = ["gap_fill_paths", "uncovered"]


def uncovered(
    island: BaseGeometry, covered: BaseGeometry, min_width_mm: float
) -> BaseGeometry:
    """Part of ``island`` outside ``covered`` that is at least ``min_width_mm`` wide."""
    gap = shapely.difference(island, covered)
    if gap.is_empty:
        return gap
    r = min_width_mm / 2
    mitre = {"join_style": "mitre", "mitre_limit": 5.0}
    opened = shapely.buffer(shapely.buffer(gap, -r * 0.999, **mitre), r * 0.999, **mitre)
    return shapely.intersection(opened, gap)


def gap_fill_paths(
    gap: BaseGeometry,
    min_width_mm: float,
    max_width_mm: float,
    sample_mm: float,
) -> list[ExtrusionPath]:
    """Beads along the middle of ``gap`` (mm geometry).

    min_width_mm : beads narrower than this are dropped (their area stays empty).
    max_width_mm : wider gaps get a bead of this width along their middle.
    sample_mm : boundary sampling step; the middle line is accurate to about ``sample_mm / 4``.
    Returns open or closed paths with role ``gap_fill`` and per-segment widths.
    """
    if gap.is_empty or gap.area < min_width_mm * min_width_mm:
        return []
    boundary = gap.boundary
    samples = shapely.get_coordinates(shapely.segmentize(boundary, sample_mm))
    if len(samples) < 4:
        return []
    samples = np.unique(np.round(samples, 7), axis=0)
    if len(samples) < 4:
        return []
    vor = Voronoi(samples)
    ridges = np.asarray(vor.ridge_vertices)
    ridges = ridges[(ridges >= 0).all(axis=1)]
    edges = shapely.linestrings(vor.vertices[ridges])
    shapely.prepare(gap)
    edges = edges[shapely.contains_properly(gap, edges)]
    if len(edges) == 0:
        return []
    # Distance to the boundary is taken to the nearest boundary sample (a k-d tree): it
    # overestimates by at most sample^2 / (8 r), 0.003 mm at 0.1 mm samples and r = 0.4 mm.
    tree = cKDTree(samples)
    ends = shapely.get_coordinates(edges).reshape(-1, 2, 2)
    radius = tree.query(ends.reshape(-1, 2))[0].reshape(-1, 2)
    keep = (radius >= min_width_mm / 2).all(axis=1)
    if not keep.any():
        return []
    lines = _pruned(shapely.get_parts(shapely.line_merge(shapely.multilinestrings(edges[keep]))), tree)
    lines = shapely.get_parts(shapely.simplify(shapely.multilinestrings(lines), sample_mm / 8))
    free = _free_ends(lines)
    paths = []
    for line, (free_start, free_end) in zip(lines, free, strict=True):
        pts = shapely.get_coordinates(line)
        if len(pts) < 2:
            continue
        r = tree.query(pts)[0]
        # A middle line stops one radius short of a wall's end; the round cap covers the end
        # but holds no melt. Reaching half a radius further fills most of it, and the cap
        # pokes out of the end face by a sliver (0.6 r^2 per end) instead of a half disc.
        if free_start:
            pts[0] = pts[0] + 0.5 * r[0] * _unit(pts[0] - pts[1])
        if free_end:
            pts[-1] = pts[-1] + 0.5 * r[-1] * _unit(pts[-1] - pts[-2])
        # The narrower end sets a segment's width, so no bead pokes out of a tapering gap.
        widths = np.clip(2 * np.minimum(r[:-1], r[1:]), min_width_mm, max_width_mm)
        closed = bool(np.allclose(pts[0], pts[-1]))
        paths.append(ExtrusionPath(pts, widths, "gap_fill", closed=closed))
    return paths


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 0 else v


def _free_ends(lines: np.ndarray) -> np.ndarray:
    """(n, 2) bool: whether each line's start / end touches no other line."""
    if len(lines) == 0:
        return np.zeros((0, 2), dtype=bool)
    ends = np.stack([shapely.get_coordinates(shapely.get_point(lines, i)) for i in (0, -1)], axis=1)
    flat = np.round(ends, 6).reshape(-1, 2)
    _, inverse, counts = np.unique(flat, axis=0, return_inverse=True, return_counts=True)
    degree = counts[inverse.reshape(-1)].reshape(-1, 2)
    closed = np.all(np.abs(ends[:, 0] - ends[:, 1]) < 1e-9, axis=1)
    return (degree == 1) & ~closed[:, None]


def _pruned(lines: np.ndarray, tree: cKDTree, rounds: int = 2) -> np.ndarray:
    """Drop spurs: branches from a junction to a free end no longer than twice the radius there.

    A medial axis sends a spur into every convex corner; the bead of the main branch already
    covers most of it, and printing both would lay melt twice where they meet.
    """
    for _ in range(rounds):
        if len(lines) < 2:
            return lines
        ends = np.round(np.stack([shapely.get_coordinates(shapely.get_point(lines, i)) for i in (0, -1)], axis=1), 6)
        flat = ends.reshape(-1, 2)
        _, inverse, counts = np.unique(flat, axis=0, return_inverse=True, return_counts=True)
        degree = counts[inverse.reshape(-1)].reshape(-1, 2)
        length = shapely.length(lines)
        radius = tree.query(flat)[0].reshape(-1, 2)
        spur_at_end = (degree[:, 1] == 1) & (degree[:, 0] >= 3) & (length <= 2 * radius[:, 0])
        spur_at_start = (degree[:, 0] == 1) & (degree[:, 1] >= 3) & (length <= 2 * radius[:, 1])
        spur = spur_at_end | spur_at_start
        if not spur.any():
            return lines
        lines = shapely.get_parts(shapely.line_merge(shapely.multilinestrings(lines[~spur])))
    return lines
