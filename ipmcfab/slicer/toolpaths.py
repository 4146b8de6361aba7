"""Stages 3-5 for one layer: loops, infill and gap fill of each island, then order and travel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

from ipmcfab.slicer.flow import ROUNDING, Flow
from ipmcfab.slicer.gapfill import gap_fill_paths, uncovered
from ipmcfab.slicer.infill import infill_paths, layer_angle_deg
from ipmcfab.slicer.ordering import order_group, order_islands
from ipmcfab.slicer.paths import ExtrusionPath, LayerPaths
from ipmcfab.slicer.perimeters import island_perimeters, opened
from ipmcfab.slicer.regions import LayerRegions
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.slicer.travel import TravelPlanner

__all__ = ["LayerPlan", "layer_toolpaths"]


@dataclass(frozen=True)
class LayerPlan:
    """What a layer needs besides its regions: bead width and start position.

    cache : island paths already planned, by island geometry and everything else they depend
        on; a prismatic part's layers repeat, so each distinct section is planned once.
    """

    width_mm: float
    position: NDArray[np.float64]
    cache: dict[tuple[object, ...], list[list[ExtrusionPath]]] | None = None


def _footprint(paths: list[ExtrusionPath], spacing_mm: float) -> shapely.Geometry:
    """Area the beads of ``paths`` fill, each counted as half a spacing either side."""
    if not paths:
        return shapely.Polygon()
    lines = np.array([shapely.LineString(p.points) for p in paths], dtype=object)
    return shapely.union_all(shapely.buffer(lines, spacing_mm / 2, cap_style="flat"))


#: Largest widening of a thin-wall bead, as a fraction of its width. assumption: keeps the
#: footprint of a wall printed as one bead within 1.5 % of the wall, under the 2 % overflow
#: bound with room for its ends, at any layer height.
MAX_WIDENING = 0.015


def _widened(path: ExtrusionPath, extra_mm: float, cap: bool = False) -> ExtrusionPath:
    if extra_mm <= 0:
        return path
    extra = np.minimum(extra_mm, MAX_WIDENING * path.widths) if cap else extra_mm
    return ExtrusionPath(path.points, path.widths + extra, path.role, path.closed)


def _island_groups(
    island: shapely.Polygon, regions: LayerRegions, settings: SliceSettings, flow: Flow
) -> list[list[ExtrusionPath]]:
    per = island_perimeters(island, flow, settings.perimeters)
    angle = layer_angle_deg(settings.infill_angle_deg, regions.index)
    # Lines cannot tile a stretch narrower than one spacing (their ends leave most of it
    # bare): such stretches go to gap fill instead.
    fill_area = per.infill_area
    thin = per.thin
    if not fill_area.is_empty:
        wide = opened(fill_area, flow.spacing_mm / 2)
        thin = thin or fill_area.area - wide.area > 1e-3
        fill_area = wide
    fill = infill_paths(
        fill_area,
        regions.solid,
        flow.spacing_mm,
        flow.width_mm,
        settings.infill_overlap * flow.width_mm,
        settings.infill_density,
        angle,
    )
    gaps: list[ExtrusionPath] = []
    if thin:
        loops = [p for depth in per.loops for p in depth]
        # The infill area counts as covered: its lines tile it at the spacing by construction.
        covered = shapely.union(_footprint(loops, flow.spacing_mm), fill_area)
        # A bead must be wider than its rounded sides, h (1 - pi/4), to hold any melt.
        min_width = max(settings.min_gap_fill_width_mm, 1.5 * flow.height_mm * ROUNDING)
        gap = uncovered(island, covered, min_width)
        gaps = gap_fill_paths(
            gap,
            min_width,
            2.0 * flow.width_mm,
            sample_mm=flow.width_mm / 6,
        )
    # Outline beads get a little wider than their footprint-exact width: a bead's rounded
    # sides hold less melt than the section's square edge (see SliceSettings.edge_compensation).
    extra = settings.edge_compensation * flow.height_mm * ROUNDING
    groups = [
        [_widened(p, extra) if p.role == "external_perimeter" else p for p in depth]
        for depth in reversed(per.loops)
    ]
    groups.append([_widened(p, extra, cap=True) for p in gaps])
    groups.append(fill)
    return groups


def layer_toolpaths(regions: LayerRegions, settings: SliceSettings, plan: LayerPlan) -> LayerPaths:
    """All extrusions of one layer, ordered, with the travel to each.

    Returns :class:`LayerPaths`; ``plan.position`` (2,) is where the nozzle starts.
    """
    flow = Flow(plan.width_mm, regions.height_mm)
    pos = np.asarray(plan.position, dtype=float)
    planner = TravelPlanner(regions.islands, flow.width_mm / 2, settings.avoid_crossing_holes)
    paths: list[ExtrusionPath] = []
    dense = settings.infill_density >= 1.0
    for k in order_islands(regions.islands, pos):
        island = regions.islands[k]
        key = (
            shapely.to_wkb(island),
            None if dense else shapely.to_wkb(regions.solid),
            regions.index % 2,
            round(regions.height_mm, 9),
            plan.width_mm,
        )
        groups = plan.cache.get(key) if plan.cache is not None else None
        if groups is None:
            groups = _island_groups(island, regions, settings, flow)
            if plan.cache is not None:
                plan.cache[key] = groups
        for group in groups:
            ordered, pos = order_group(group, pos, settings.seam)
            paths.extend(ordered)
    if paths:
        ends = np.array([p.end for p in paths])
        starts = np.vstack([np.asarray(plan.position, dtype=float)[None, :], ends[:-1]])
        routes = planner.routes(starts, np.array([p.start for p in paths]))
    else:
        routes = []
    travels = [r.points for r in routes]
    hops = [r.hop for r in routes]
    return LayerPaths(
        index=regions.index,
        top_z_mm=regions.top_z_mm,
        height_mm=regions.height_mm,
        paths=tuple(paths),
        travels=tuple(travels),
        hops=tuple(hops),
    )
