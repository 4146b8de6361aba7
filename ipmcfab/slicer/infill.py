"""Stage 4, infill: straight parallel lines, solid at exactly the bead spacing.

Lines are laid across the infill area at angle ``angle_deg``; their count is the area's width
across the lines divided by the spacing, centred, so the beads tile that width. Each line is
clipped to the area grown by the set overlap into the innermost loop, so line ends bond to it.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry.base import BaseGeometry

from ipmcfab.slicer.paths import ExtrusionPath, Role

__all__ = ["rectilinear_lines", "infill_paths", "layer_angle_deg"]


def rectilinear_lines(
    area: BaseGeometry, clip: BaseGeometry, spacing_mm: float, angle_deg: float
) -> list[np.ndarray]:
    """Parallel segments ``spacing_mm`` apart tiling ``area``, cut to ``clip``.

    area : the region the beads must cover (it sets the line positions).
    clip : the region the centre lines may occupy (``area`` grown by the overlap).
    Returns a list of (2, 2) arrays, each a segment start and end (mm).
    """
    if area.is_empty or clip.is_empty:
        return []
    rot_area = affinity.rotate(area, -angle_deg, origin=(0.0, 0.0))
    rot_clip = affinity.rotate(clip, -angle_deg, origin=(0.0, 0.0))
    x0, y0, x1, y1 = rot_area.bounds
    cx0, _, cx1, _ = rot_clip.bounds
    span = y1 - y0
    count = max(1, round(span / spacing_mm))
    first = y0 + (span - count * spacing_mm) / 2 + spacing_mm / 2
    ys = first + spacing_mm * np.arange(count)
    coords = np.empty((count, 2, 2))
    coords[:, 0, 0], coords[:, 1, 0] = cx0 - 1.0, cx1 + 1.0
    coords[:, :, 1] = ys[:, None]
    cut = shapely.intersection(shapely.linestrings(coords), rot_clip)
    parts = shapely.get_parts(cut)
    parts = parts[shapely.get_type_id(parts) == 1]
    parts = parts[shapely.length(parts) > 1e-3]
    if len(parts) == 0:
        return []
    back = affinity.rotate(shapely.multilinestrings(parts), angle_deg, origin=(0.0, 0.0))
    segments = []
    for line in shapely.get_parts(back):
        pts = shapely.get_coordinates(line)
        segments.append(np.array([pts[0], pts[-1]]))
    return segments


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
    for region, spacing, role in jobs:
        if region.is_empty or region.area < 1e-6:
            continue
        clip = shapely.buffer(region, grow, join_style="mitre", mitre_limit=2.0)
        for seg in rectilinear_lines(region, clip, spacing, angle_deg):
            paths.append(ExtrusionPath(seg, np.array([width_mm]), role))
    return paths


def layer_angle_deg(base_deg: float, layer_index: int) -> float:
    """Infill direction of a layer: the base angle, turned 90 degrees every other layer."""
    return math.fmod(base_deg + 90.0 * (layer_index % 2), 180.0)
