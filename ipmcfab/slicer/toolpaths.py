"""Stages 3-5: loops, infill and gap fill of each island, then order and travel per layer.

Planning an island (its loops, gap fill and infill) depends on nothing but the island and the
layer's settings, so :func:`plan_islands` plans every distinct island of the part once, the
loop geometry of all of them in a few GEOS calls spread over threads; :func:`order_layer`
then orders one layer's planned paths from wherever the nozzle is, which chains the layers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ipmcfab.progress import ProgressCallback, report
from ipmcfab.slicer.flow import ROUNDING, Flow
from ipmcfab.slicer.gapfill import gap_fill_paths, reachable, uncovered
from ipmcfab.slicer.geos import GeosThreads, available_cpus
from ipmcfab.slicer.infill import infill_paths, layer_angle_deg
from ipmcfab.slicer.ordering import order_group, order_islands
from ipmcfab.slicer.paths import ExtrusionPath, LayerPaths
from ipmcfab.slicer.perimeters import IslandPerimeters, island_loops, loop_regions
from ipmcfab.slicer.regions import LayerRegions
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.slicer.travel import GrownHoles, TravelPlanner

__all__ = [
    "IslandGroups",
    "IslandPlan",
    "GapFills",
    "plan_islands",
    "order_layer",
    "planning_threads",
    "LOST_MIN_FRACTION",
]


#: Paths of one island in print order of their groups: inner loops to outer loop, gap fill,
#: infill; each group is ordered by nearest neighbour when the layer is ordered.
IslandGroups = list[list[ExtrusionPath]]

#: Most threads for the loop geometry. assumption: beyond a few, each slice of a GEOS call is
#: too short to repay handing it to a thread.
MAX_PLANNING_THREADS = 4


def _footprint(paths: list[ExtrusionPath], spacing_mm: float) -> shapely.Geometry:
    """Area the beads of ``paths`` fill, each counted as half a spacing either side."""
    if not paths:
        return shapely.Polygon()
    lines = np.array([shapely.LineString(p.points) for p in paths], dtype=object)
    return shapely.union_all(shapely.buffer(lines, spacing_mm / 2, cap_style="flat"))


def _widened(path: ExtrusionPath, extra_mm: float) -> ExtrusionPath:
    """``path`` with its beads ``extra_mm`` wider."""
    if extra_mm <= 0:
        return path
    return ExtrusionPath(path.points, path.widths + extra_mm, path.role, path.closed)


class GapFills:
    """:func:`gap_fill_paths` that fills each distinct piece of gap once per slice.

    Islands that differ (a pocket here, a block there) often share most of their thin walls:
    each connected piece of a gap is filled on its own (its middle line depends on its own
    outline only) and remembered by its exact outline and the bead limits.
    """

    def __init__(self) -> None:
        self._done: dict[tuple[bytes, float, float, float], list[ExtrusionPath]] = {}

    def __call__(
        self, gap: BaseGeometry, min_width_mm: float, max_width_mm: float, sample_mm: float
    ) -> list[ExtrusionPath]:
        paths: list[ExtrusionPath] = []
        if gap.is_empty:
            return paths
        for piece in shapely.get_parts(gap):
            key = (shapely.to_wkb(piece), min_width_mm, max_width_mm, sample_mm)
            if key not in self._done:
                # Samples a quarter of the piece's mean width apart (2 area / perimeter for a
                # strip), at most ``sample_mm``: a thin rib needs them close, a wide wall not.
                mean_width = 2 * piece.area / max(piece.length, 1e-9)
                step = min(sample_mm, max(mean_width / 4, sample_mm / 3))
                self._done[key] = gap_fill_paths(piece, min_width_mm, max_width_mm, step)
            paths.extend(self._done[key])
        return paths


@dataclass(frozen=True)
class IslandPlan:
    """One island's paths and what of it is left out.

    groups : :data:`IslandGroups`, in print order.
    lost : the area (mm^2 geometry) narrower than the minimum bead, which gets no bead; only
        pieces of at least :data:`LOST_MIN_MM2` count (empty when nothing is lost).
    """

    groups: IslandGroups
    lost: BaseGeometry


#: Smallest piece of an island counted as a feature left out (mm^2), as a fraction of the
#: minimum bead squared. assumption: a quarter; the very corner a round opening takes from a
#: sharp convex corner is (1 - pi/4) r^2, a twentieth of it at 90 deg, and is no feature.
LOST_MIN_FRACTION = 0.25


def _thin_wall_widened(
    path: ExtrusionPath, height_mm: float, deficit: float, settings: SliceSettings
) -> ExtrusionPath:
    """A bead that is a whole wall, widened until it lacks at most ``deficit`` of its melt.

    Its rounded sides leave ``h (1 - pi/4)`` of the wall's width empty (a share of
    ``h (1 - pi/4) / w`` of the melt); widening the bead by ``c h (1 - pi/4)`` puts a share
    ``c`` of that back and pushes the same out over the wall's faces as overflow. With a
    deficit allowed (thin layers), the widening is also held to ``thin_wall_widening`` x
    the width, which keeps the footprint within the 2 % overflow bound; with none (from
    ``thin_wall_full_melt_from_mm`` up) the whole melt goes in.
    """
    loss = height_mm * ROUNDING
    if deficit <= 0:
        share = np.ones_like(path.widths)
    else:
        wanted = np.maximum(settings.edge_compensation, 1.0 - deficit * path.widths / loss)
        share = np.clip(np.minimum(wanted, settings.thin_wall_widening * path.widths / loss), 0, 1)
    return ExtrusionPath(path.points, path.widths + share * loss, path.role, path.closed)


def _island_groups(
    island: shapely.Polygon,
    per: IslandPerimeters,
    regions: LayerRegions,
    settings: SliceSettings,
    flow: Flow,
    beads: tuple[float, float, float],
    fills: GapFills,
) -> IslandPlan:
    """One island's plan from its loops ``per``: gap fill, infill, the groups in order.

    beads : (narrowest, widest) bead width laid on its own (mm), and the nozzle bore (mm).
    fills : the gap fill, remembering what it has filled.
    """
    angle = layer_angle_deg(settings.infill_angle_deg, regions.index)
    min_bead, max_bead, nozzle = beads
    infill_area, narrow = _narrow_infill(per.infill_area, max_bead, settings)
    walls: list[ExtrusionPath] = []
    slivers: list[ExtrusionPath] = []
    lost: BaseGeometry = shapely.Polygon()
    fill = infill_paths(
        infill_area,
        regions.solid,
        flow.spacing_mm,
        flow.width_mm,
        settings.infill_overlap * flow.width_mm,
        settings.infill_density,
        angle,
    )
    if not narrow.is_empty:
        # Straight lines across a strip no wider than one bead are short chords: their ends
        # overlap the loops by more than they fill, and where they run tangent to a tight
        # inner radius they leave wedges bare. One bead along the strip's middle fills it.
        slivers = fills(
            narrow, 1.5 * flow.height_mm * ROUNDING, max_bead, sample_mm=flow.width_mm / 6
        )
    if per.thin:
        loops = [p for depth in per.loops for p in depth]
        # The infill area counts as covered: its lines tile it at the spacing by construction.
        covered = shapely.union(_footprint(loops, flow.spacing_mm), per.infill_area)
        # Neighbouring beads overlap by their rounded sides, h (1 - pi/4): a gap narrower than
        # that is no void.
        overlap = flow.height_mm * ROUNDING
        gap = uncovered(island, covered, overlap)
        if not gap.is_empty:
            parts = shapely.get_parts(gap)
            # A gap reaching the outline is a feature of the part (a thin wall, fin, rib, tip):
            # it gets beads of at least the minimum width, and what is narrower is left out.
            # A gap enclosed by beads is a sliver between them: filled at whatever width.
            outside = shapely.dwithin(parts, island.boundary, flow.width_mm / 4)
            feature = shapely.union_all(parts[outside])
            printable = reachable(island, min_bead)
            if island.area - printable.area >= LOST_MIN_FRACTION * min_bead**2:
                lost = _lost(island, printable, min_bead)
                feature = shapely.intersection(feature, printable)
            walls = fills(feature, min_bead, max_bead, sample_mm=flow.width_mm / 4)
            if not outside.all():
                # A bead must be wider than its rounded sides to hold any melt; the samples
                # must be as close as the sliver is wide for its middle line to be found.
                floor = 1.5 * overlap
                slivers += fills(
                    shapely.union_all(parts[~outside]),
                    floor,
                    max_bead,
                    sample_mm=min(flow.width_mm / 6, floor),
                )
    # Outline beads get a little wider than their footprint-exact width: a bead's rounded
    # sides hold less melt than the section's square edge (see SliceSettings.edge_compensation).
    extra = settings.edge_compensation * flow.height_mm * ROUNDING
    groups = [
        [_widened(p, extra) if p.role == "external_perimeter" else p for p in depth]
        for depth in reversed(per.loops)
    ]
    deficit = settings.thin_wall_deficit(nozzle, flow.height_mm)
    # A sliver's width was measured between the neighbours' spacing lines; a bead whose
    # neighbours sit that far apart is h (1 - pi/4) wider (Flow.from_spacing), and the extra
    # fills the void between their rounded sides, inside the part.
    groups.append(
        [_thin_wall_widened(p, flow.height_mm, deficit, settings) for p in walls]
        + [_widened(p, flow.height_mm * ROUNDING) for p in slivers]
    )
    groups.append(fill)
    return IslandPlan(groups, lost)


def _narrow_infill(
    area: BaseGeometry, max_bead_mm: float, settings: SliceSettings
) -> tuple[BaseGeometry, BaseGeometry]:
    """Split ``area`` into what gets infill lines and the strips one bead covers whole.

    Only for solid infill: a sparse pattern is meant to leave space.
    """
    if area.is_empty or settings.infill_density < 1.0:
        return area, shapely.Polygon()
    parts = shapely.get_parts(area)
    # A strip narrower than the widest bead vanishes when shrunk by half of it.
    narrow = shapely.is_empty(shapely.buffer(parts, -0.999 * max_bead_mm / 2, quad_segs=2))
    if not narrow.any():
        return area, shapely.Polygon()
    return shapely.union_all(parts[~narrow]), shapely.union_all(parts[narrow])


def _lost(island: shapely.Polygon, printable: BaseGeometry, min_bead_mm: float) -> BaseGeometry:
    """The pieces of ``island`` outside ``printable`` large enough to count as features."""
    rest = shapely.get_parts(shapely.difference(island, printable))
    big = rest[shapely.area(rest) >= LOST_MIN_FRACTION * min_bead_mm**2]
    return shapely.union_all(big) if len(big) else shapely.Polygon()


def planning_threads() -> int:
    """Threads :func:`plan_islands` uses by default: the CPUs this process may run on, capped."""
    return max(1, min(MAX_PLANNING_THREADS, available_cpus()))


def _island_key(
    island: shapely.Polygon, regions: LayerRegions, settings: SliceSettings, width_mm: float
) -> tuple[object, ...]:
    """Everything an island's plan depends on; a prismatic part's layers repeat these."""
    return (
        shapely.to_wkb(island),
        None if settings.infill_density >= 1.0 else shapely.to_wkb(regions.solid),
        regions.index % 2,  # the infill direction alternates
        round(regions.height_mm, 9),
        width_mm,
    )


def plan_islands(
    layers: Sequence[LayerRegions],
    settings: SliceSettings,
    width_mm: float,
    beads_mm: tuple[float, float, float],
    threads: int | None = None,
    progress: ProgressCallback | None = None,
) -> list[list[IslandPlan]]:
    """Plan every island of ``layers``: per layer, one :class:`IslandPlan` per island.

    width_mm : bead width (mm). beads_mm : narrowest and widest bead laid on its own, and the
    nozzle bore (mm).
    threads : threads for the GEOS work (default
    :func:`planning_threads`); the plans do not depend on it. Islands that repeat (same
    outline, height, infill direction) are planned once.
    """
    keys = [[_island_key(isl, reg, settings, width_mm) for isl in reg.islands] for reg in layers]
    jobs: dict[tuple[object, ...], tuple[shapely.Polygon, LayerRegions]] = {}
    for reg, layer_keys in zip(layers, keys, strict=True):
        for isl, key in zip(reg.islands, layer_keys, strict=True):
            jobs.setdefault(key, (isl, reg))
    todo = list(jobs.values())
    flows = [Flow(width_mm, reg.height_mm) for _, reg in todo]
    with GeosThreads(planning_threads() if threads is None else threads) as geos:
        loops = loop_regions(
            np.array([isl for isl, _ in todo], dtype=object),
            np.array([f.width_mm for f in flows]),
            np.array([f.spacing_mm for f in flows]),
            settings.perimeters,
            geos,
        )
    planned: dict[tuple[object, ...], IslandPlan] = {}
    fills = GapFills()
    for i, (key, (island, reg)) in enumerate(jobs.items()):
        per = island_loops(loops, i, width_mm)
        planned[key] = _island_groups(island, per, reg, settings, flows[i], beads_mm, fills)
        report(progress, i + 1, len(jobs), "planning paths")
    return [[planned[k] for k in layer_keys] for layer_keys in keys]


def order_layer(
    regions: LayerRegions,
    plans: Sequence[IslandPlan],
    settings: SliceSettings,
    width_mm: float,
    position: NDArray[np.float64],
    holes: GrownHoles | None = None,
) -> LayerPaths:
    """All extrusions of one layer, ordered, with the travel to each.

    plans : :func:`plan_islands`'s plan for each island of ``regions``.
    position : (2,) where the nozzle starts (mm). Returns :class:`LayerPaths`.
    holes : the travel planner's grown holes from the layers ordered before (default: none).
    """
    start = np.asarray(position, dtype=float)
    pos = start
    planner = TravelPlanner(regions.islands, width_mm / 2, settings.avoid_crossing_holes, holes)
    paths: list[ExtrusionPath] = []
    for k in order_islands(regions.islands, pos):
        for group in plans[k].groups:
            ordered, pos = order_group(group, pos, settings.seam)
            paths.extend(ordered)
    travels: tuple[NDArray[np.float64], ...] = ()
    hops: tuple[bool, ...] = ()
    if paths:
        # travel i runs from where path i - 1 ends (the start, for the first) to where path i
        # starts: one gather from all points instead of two small arrays per path
        lengths = np.array([len(p.points) for p in paths])
        last = np.cumsum(lengths) - 1
        flat = np.concatenate([p.points for p in paths])
        moves = np.empty((len(paths), 2, 2))
        moves[0, 0] = start
        moves[1:, 0] = flat[last[:-1]]
        moves[:, 1] = flat[last - lengths + 1]
        travels, hops = planner.routes(moves[:, 0], moves[:, 1])
    return LayerPaths(
        index=regions.index,
        top_z_mm=regions.top_z_mm,
        height_mm=regions.height_mm,
        paths=tuple(paths),
        travels=travels,
        hops=hops,
    )
