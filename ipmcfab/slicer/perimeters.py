"""Stage 3, perimeters: loops around each island, outermost centred half a width inside.

Loop ``k`` runs along the boundary of the island shrunk by ``w / 2 + k * s`` (``w`` width,
``s`` spacing of the bead). Before a loop is laid, the shrunk area is *opened* (shrunk and
grown by ``s / 2``): where it is narrower than one spacing, two sides of the loop would land
on each other, so that part is left to gap fill instead. A wall narrower than about two
widths therefore gets no loop but a single bead of its own width (``gapfill``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ipmcfab.slicer.flow import Flow
from ipmcfab.slicer.paths import ExtrusionPath

__all__ = ["IslandPerimeters", "island_perimeters", "ring_paths", "opened"]

_JOIN = {"join_style": "mitre", "mitre_limit": 5.0}


@dataclass(frozen=True)
class IslandPerimeters:
    """Loops of one island and what they leave inside.

    loops : the loops grouped by depth, outermost (depth 0) first.
    inner : centre-line region of the innermost loop (empty without loops).
    infill_area : area left for infill, the innermost loop's bead excluded (mm^2 geometry).
    thin : True when some of the island was too narrow for a loop (then gap fill is needed).
    """

    loops: tuple[tuple[ExtrusionPath, ...], ...]
    inner: BaseGeometry
    infill_area: BaseGeometry
    thin: bool


def ring_paths(region: BaseGeometry, width_mm: float, role: str) -> list[ExtrusionPath]:
    """One closed path per ring (outlines counter-clockwise, holes clockwise) of ``region``."""
    region = shapely.orient_polygons(shapely.simplify(region, 0.01))
    paths = []
    for poly in shapely.get_parts(region):
        if not isinstance(poly, Polygon) or poly.is_empty:
            continue
        for ring in (poly.exterior, *poly.interiors):
            pts = np.asarray(ring.coords, dtype=float)
            if len(pts) < 4:
                continue
            widths = np.full(len(pts) - 1, width_mm)
            paths.append(ExtrusionPath(pts, widths, role, closed=True))  # type: ignore[arg-type]
    return paths


def opened(region: BaseGeometry, radius: float) -> BaseGeometry:
    """``region`` without the parts narrower than ``2 * radius`` (a morphological opening)."""
    # Mitred both ways, so convex corners come back sharp: only what is narrower than
    # 2 * radius is lost, not the corners.
    opened = shapely.buffer(shapely.buffer(region, -radius, **_JOIN), radius, **_JOIN)
    return shapely.intersection(opened, region)


def island_perimeters(island: Polygon, flow: Flow, count: int) -> IslandPerimeters:
    """Lay ``count`` loops of bead ``flow`` inside ``island`` (mm).

    Returns :class:`IslandPerimeters`. With ``count == 0`` the whole island is infill area.
    """
    w, s = flow.width_mm, flow.spacing_mm
    if count == 0:
        return IslandPerimeters((), shapely.Polygon(), island, False)
    loops: list[tuple[ExtrusionPath, ...]] = []
    raw = shapely.buffer(island, -w / 2, **_JOIN)
    current = opened(raw, s / 2)
    # Loss to the opening (area a loop cannot reach) tells whether gap fill has work to do.
    lost = raw.area - current.area
    inner: BaseGeometry = shapely.Polygon()
    for depth in range(count):
        if current.is_empty:
            break
        role = "external_perimeter" if depth == 0 else "perimeter"
        loops.append(tuple(ring_paths(current, w, role)))
        inner = current
        if depth + 1 < count:
            raw = shapely.buffer(current, -s, **_JOIN)
            current = opened(raw, s / 2)
            lost += raw.area - current.area
    infill_area = shapely.buffer(inner, -s / 2, **_JOIN) if not inner.is_empty else inner
    thin = inner.is_empty or lost > 1e-3
    return IslandPerimeters(tuple(loops), inner, infill_area, thin)
