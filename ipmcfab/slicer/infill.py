"""Stage 4, infill: straight parallel lines, solid at exactly the bead spacing.

Lines are laid across the infill area at angle ``angle_deg``; their count is the area's width
across the lines divided by the spacing, centred, so the beads tile that width. Each line is
clipped to the area grown by the set overlap into the innermost loop, so line ends bond to it.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ipmcfab.slicer.paths import ExtrusionPath, Role

__all__ = ["rectilinear_lines", "infill_paths", "layer_angle_deg"]


def _rotated_edges(geometry: BaseGeometry, angle_deg: float) -> np.ndarray:
    """(m, 2, 2) every ring edge of ``geometry``, turned by ``-angle_deg`` about the origin."""
    rings = shapely.get_rings(shapely.get_parts(geometry))
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    rot = coords @ np.array([[c, -s], [s, c]])
    same = ring[1:] == ring[:-1]
    return np.stack([rot[:-1][same], rot[1:][same]], axis=1)


def rectilinear_lines(
    area: BaseGeometry, clip: BaseGeometry, spacing_mm: float, angle_deg: float
) -> list[np.ndarray]:
    """Parallel segments ``spacing_mm`` apart tiling ``area``, cut to ``clip``.

    area : the region the beads must cover (it sets the line positions).
    clip : the region the centre lines may occupy (``area`` grown by the overlap).
    Returns a list of (2, 2) arrays, each a segment start and end (mm).

    The cut is a scanline fill: each line meets the clip's edges at sorted crossings, and
    even-odd pairs of crossings are the inside stretches (half-open edges, so a line through a
    vertex counts it once).
    """
    if area.is_empty or clip.is_empty:
        return []
    area_edges = _rotated_edges(area, angle_deg)
    y0, y1 = area_edges[:, :, 1].min(), area_edges[:, :, 1].max()
    span = y1 - y0
    count = max(1, round(span / spacing_mm))
    first = y0 + (span - count * spacing_mm) / 2 + spacing_mm / 2
    ys = first + spacing_mm * np.arange(count)
    edges = _rotated_edges(clip, angle_deg)
    ea, eb = edges[:, 0], edges[:, 1]
    lo, hi = np.minimum(ea[:, 1], eb[:, 1]), np.maximum(ea[:, 1], eb[:, 1])
    # ys ascends, so the lines an edge crosses (lo <= y < hi) are one run of indices
    begin = np.searchsorted(ys, lo, side="left")
    runs = np.maximum(np.searchsorted(ys, hi, side="left") - begin, 0)
    total = int(runs.sum())
    if total == 0:
        return []
    edge_i = np.repeat(np.arange(len(lo)), runs)
    line_i = np.arange(total) - np.repeat(np.cumsum(runs) - runs, runs) + begin[edge_i]
    t = (ys[line_i] - ea[edge_i, 1]) / (eb[edge_i, 1] - ea[edge_i, 1])
    x = ea[edge_i, 0] + t * (eb[edge_i, 0] - ea[edge_i, 0])
    order = np.lexsort((edge_i, x, line_i))
    line_i, x = line_i[order], x[order]
    # crossings come in pairs per line (closed rings): 0-1, 2-3, ...
    rank = np.arange(len(x)) - np.searchsorted(line_i, line_i)
    start = (rank % 2 == 0)[:-1]
    xs, xe, yl = x[:-1][start], x[1:][start], ys[line_i[:-1][start]]
    keep = xe - xs > 1e-3
    xs, xe, yl = xs[keep], xe[keep], yl[keep]
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    back = np.array([[c, s], [-s, c]])
    pts = np.stack([np.column_stack([xs, yl]), np.column_stack([xe, yl])], axis=1) @ back
    return list(pts)


def infill_paths(
    area: BaseGeometry,
    solid: BaseGeometry,
    spacing_mm: float,
    width_mm: float,
    overlap_mm: float,
    density: float,
    angle_deg: float,
) -> list[ExtrusionPath]:
    """Infill of ``area``: solid lines in ``solid``, lines ``spacing / density`` apart elsewhere.

    overlap_mm : how far line ends reach beyond ``area`` (the inner edge of the innermost
        loop's bead) into that bead. Zero puts the exact volume in; more bonds line ends to
        the loop at the cost of that much excess melt per line end.
    """
    if area.is_empty:
        return []
    grow = overlap_mm
    jobs: list[tuple[BaseGeometry, float, Role]] = []
    if density >= 1.0 - 1e-9:
        jobs.append((area, spacing_mm, "solid_infill"))
    else:
        dense = shapely.intersection(area, solid)
        sparse = shapely.difference(area, solid)
        jobs.append((dense, spacing_mm, "solid_infill"))
        jobs.append((sparse, spacing_mm / density, "infill"))
    paths = []
    widths = np.array([width_mm])
    widths.flags.writeable = False  # one array for every line: read-only, so none can change
    for region, spacing, role in jobs:
        if region.is_empty or region.area < 1e-6:
            continue
        clip = shapely.buffer(region, grow, join_style="mitre", mitre_limit=2.0)
        for seg in rectilinear_lines(region, clip, spacing, angle_deg):
            paths.append(ExtrusionPath.from_valid(seg, widths, role, False))
    return paths


def layer_angle_deg(base_deg: float, layer_index: int) -> float:
    """Infill direction of a layer: the base angle, turned 90 degrees every other layer."""
    return math.fmod(base_deg + 90.0 * (layer_index % 2), 180.0)
