"""Two-tool slicing: the precursor (T0) everywhere but the electrode gaps, the mask (T1) there.

The stages are the single-material slicer's (:mod:`ipmcfab.slicer.pipeline`), called as they
are: place, layers, regions. Then each layer's section is split with shapely into the mask
strips (:func:`~ipmcfab.slicer.mask.layer_strips`) and the rest, and both regions, with a purge
tower, go through the same :func:`~ipmcfab.slicer.toolpaths.plan_islands` and
:func:`~ipmcfab.slicer.toolpaths.order_layer` as any part: the mask gets the same dense loops
and infill the precursor does.

Tool order: a layer starts with the tool the previous layer ended with, so each layer that
needs both tools has exactly one change (at most one per tool per layer). After a change the
incoming tool, just reheated from standby, first lays one layer of the purge tower, whose
footprint holds the larger of the two purge volumes at the thinnest layer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ipmcfab.errors import MeshError, PrintabilityError
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.slicer.budget import check_budget
from ipmcfab.slicer.layers import slice_layers
from ipmcfab.slicer.leftout import LeftOut, left_out
from ipmcfab.slicer.mask import MaskPlan, layer_strips
from ipmcfab.slicer.meshes import SolidMesh
from ipmcfab.slicer.paths import ExtrusionPath, LayerPaths
from ipmcfab.slicer.pipeline import MIN_SEGMENT_MM, _bed_offset, _check_fits
from ipmcfab.slicer.program import prime_line_mm
from ipmcfab.slicer.regions import LayerRegions, layer_regions
from ipmcfab.slicer.settings import SliceSettings, check_compatible
from ipmcfab.slicer.toolpaths import IslandPlan, order_layer, plan_islands
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer

if TYPE_CHECKING:
    import trimesh

    from ipmcfab.geometry.part import Part

__all__ = [
    "ToolRun",
    "MaskedLayer",
    "MaskedSliceResult",
    "slice_masked",
    "tower_side_mm",
    "mask_slice_settings",
    "TOWER_GAP_MM",
    "MIN_TOWER_MM",
]

#: Clearance between the part and the purge tower (mm). assumption: room for a nozzle's
#: shroud to pass, 5 mm.
TOWER_GAP_MM = 5.0
#: Narrowest tower (mm). assumption: a 6 mm square stands up to 150 mm on a hot bed.
MIN_TOWER_MM = 6.0
#: Section area below which a tool has nothing in a layer (mm^2). assumption: a hundredth of
#: a 0.1 mm-square bead; shapely leaves slivers of 1e-12 mm^2 after a difference.
_EMPTY_MM2 = 1e-3


@dataclass(frozen=True)
class ToolRun:
    """One tool's turn in a layer.

    tool : 0 (part material) or 1 (mask). change : a tool change comes before it.
    tower : its purge-tower layer (None when it prints none). paths : its part extrusions.
    """

    tool: int
    change: bool
    tower: LayerPaths | None
    paths: LayerPaths


@dataclass(frozen=True)
class MaskedLayer:
    """A layer: its tool runs in print order and the mask region it was split with (mm)."""

    index: int
    top_z_mm: float
    height_mm: float
    runs: tuple[ToolRun, ...]
    strip: BaseGeometry
    section: BaseGeometry

    @property
    def tool_changes(self) -> int:
        """Tool changes in this layer."""
        return sum(r.change for r in self.runs)


@dataclass(frozen=True)
class MaskedSliceResult:
    """A part sliced for two tools.

    gcode : the program. layers : per layer, the tool runs. plan : the mask plan.
    materials : (T0, T1). tower : the purge tower's footprint (bed, mm).
    extruded_volume_mm3 : (T0, T1) melt laid into the part (tower and prime excluded).
    tower_volume_mm3 : (T0, T1) melt laid into the tower. filament_mm : (T0, T1) pushed.
    """

    name: str
    gcode: str
    layers: tuple[MaskedLayer, ...]
    plan: MaskPlan
    materials: tuple[Material, Material]
    solid: SolidMesh
    offset_mm: NDArray[np.float64]
    tower: BaseGeometry
    extruded_volume_mm3: tuple[float, float]
    tower_volume_mm3: tuple[float, float]
    filament_mm: tuple[float, float]
    settings: SliceSettings = field(repr=False)
    left_out: LeftOut | None = None

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The part as placed on the bed (mm)."""
        return self.solid.to_trimesh()

    @property
    def tool_changes(self) -> tuple[int, ...]:
        """Tool changes per layer."""
        return tuple(layer.tool_changes for layer in self.layers)

    def flat_layers(self) -> tuple[tuple[LayerPaths, tuple[int, ...]], ...]:
        """Per layer, all paths in print order as one LayerPaths, and the tool of each path."""
        out = []
        for layer in self.layers:
            paths: list[ExtrusionPath] = []
            travels: list[NDArray[np.float64]] = []
            hops: list[bool] = []
            tools: list[int] = []
            for run in layer.runs:
                for lp in (run.tower, run.paths):
                    if lp is None:
                        continue
                    paths += lp.paths
                    travels += lp.travels
                    hops += lp.hops
                    tools += [run.tool] * len(lp.paths)
            flat = LayerPaths(
                layer.index,
                layer.top_z_mm,
                layer.height_mm,
                tuple(paths),
                tuple(travels),
                tuple(hops),
            )
            out.append((flat, tuple(tools)))
        return tuple(out)


def _islands(geometry: BaseGeometry) -> tuple[Polygon, ...]:
    parts = [p for p in shapely.get_parts(geometry) if isinstance(p, Polygon) and p.area > 0]
    return tuple(sorted(parts, key=lambda p: -p.area))


def _restricted(reg: LayerRegions, area: BaseGeometry) -> LayerRegions:
    """``reg`` cut to ``area``: islands, top, bottom and solid inside it."""
    return LayerRegions(
        index=reg.index,
        top_z_mm=reg.top_z_mm,
        height_mm=reg.height_mm,
        islands=_islands(area),
        top=shapely.intersection(reg.top, area),
        bottom=shapely.intersection(reg.bottom, area),
        solid=shapely.intersection(reg.solid, area),
    )


def tower_side_mm(purge_mm3: tuple[float, float], layer_heights_mm: NDArray[np.float64]) -> float:
    """Side of the square purge tower (mm): one layer holds the larger purge volume.

    The thinnest layer sets it (a x a x h >= purge), never below :data:`MIN_TOWER_MM`.
    """
    h = float(np.min(layer_heights_mm))
    return max(MIN_TOWER_MM, math.sqrt(max(purge_mm3) / h))


def _tower_square(
    placed: SolidMesh, side_mm: float, printer: Printer, settings: SliceSettings, name: str
) -> Polygon:
    """The tower's square beside the part: right of it, else left; refused if neither fits."""
    lo, hi = placed.bounds
    y0 = 0.5 * (lo[1] + hi[1]) - 0.5 * side_mm
    margin = settings.bed_margin_mm
    prime = shapely.LineString(prime_line_mm(settings)).buffer(2.0)
    for x0 in (hi[0] + TOWER_GAP_MM, lo[0] - TOWER_GAP_MM - side_mm):
        square = shapely.box(x0, y0, x0 + side_mm, y0 + side_mm)
        inside = margin <= x0 and x0 + side_mm <= printer.build_x_mm - margin
        inside = inside and margin <= y0 and y0 + side_mm <= printer.build_y_mm - margin
        if inside and not (settings.prime_length_mm > 0 and square.intersects(prime)):
            return square
    raise PrintabilityError(
        f"part {name}: no room on the {printer.build_x_mm:g} mm bed for the {side_mm:.1f} mm "
        "purge tower beside it: use a smaller part or a larger printer",
        field="mask_material",
    )


def mask_slice_settings(settings: SliceSettings, plan: MaskPlan) -> SliceSettings:
    """The mask tool's slicer settings: the part's, with the mask's bead (``plan.bead_mm``).

    A strip is a few beads across (1 x 0.8 mm on the preset), so the rounded ends of its beads
    weigh: with the part's 0.45 mm bead the mask's deposit stood 14 % of the strip area out of
    it, with 0.25 mm about 1 % (docs/masking.md). The bead limits follow the width.
    """
    width = plan.bead_mm
    return settings.model_copy(
        update={
            # A skin is one mask bead deep and a few mm long: its two round ends already
            # take ~1.3 % of its area out of it, so the one-bead wall's widening (1.8 % of
            # the width, standing out of both faces) has no room in the 2 % bound. A skin is
            # no membrane wall (its sides lie on the face and on the precursor's bead), so its
            # bead keeps the plain width (docs/masking.md).
            "thin_wall_widening": 0.0,
            "extrusion_width_mm": width,
            "max_bead_width_mm": None
            if settings.max_bead_width_mm is None
            else max(settings.max_bead_width_mm, width),
        }
    )


def _tool_sequence(present: list[tuple[bool, bool]]) -> list[list[tuple[int, bool]]]:
    """Per layer, the (tool, change-before-it) runs: start with the tool last used."""
    current: int | None = None
    out = []
    for has in present:
        tools = [t for t in (0, 1) if has[t]]
        if current in tools:
            tools.remove(current)
            tools.insert(0, current)
        runs = []
        for t in tools:
            runs.append((t, current is not None and t != current))
            current = t
        out.append(runs)
    return out


def slice_masked(
    part: Part,
    material: Material,
    plan: MaskPlan,
    printer: Printer,
    settings: SliceSettings | None = None,
    progress: ProgressCallback | None = None,
    threads: int | None = None,
    strict: bool = False,
) -> MaskedSliceResult:
    """Slice ``part`` for two tools: ``material`` (T0) and ``plan.mask`` (T1) on its gaps.

    Raises what :func:`~ipmcfab.slicer.pipeline.slice_part` raises, and PrintabilityError when
    the purge tower does not fit beside the part. Nothing is written to disk.
    """
    from ipmcfab.slicer.toolchange import write_two_tool_program

    settings = settings or SliceSettings()
    name, mesh = part.name, part.mesh
    if not mesh.is_watertight or not mesh.is_volume:
        raise MeshError(f"mesh of {name} is not watertight (has holes or open edges): repair it")
    mask = plan.mask.as_material()
    mask_settings = mask_slice_settings(settings, plan)
    check_compatible(settings, material, printer)
    check_compatible(mask_settings, mask, printer)
    solid = SolidMesh.from_trimesh(mesh, name)
    offset = _bed_offset(solid.bounds, printer)
    placed = solid.translated(offset)
    _check_fits(placed, name, printer, settings)
    check_budget(placed, settings, printer, name)
    layers = slice_layers(placed, settings.layer_height_mm, settings.first_layer_mm(), progress)
    regions = layer_regions(layers, settings.solid_layers, settings.infill_density >= 1.0)
    strips = layer_strips(plan, regions, offset)
    sections = [shapely.union_all(list(r.islands)) for r in regions]
    t1 = [shapely.intersection(s, strip) for s, strip in zip(sections, strips, strict=True)]
    t0 = [shapely.difference(s, strip) for s, strip in zip(sections, strips, strict=True)]
    present = [(a.area > _EMPTY_MM2, b.area > _EMPTY_MM2) for a, b in zip(t0, t1, strict=True)]
    sequence = _tool_sequence(present)
    changes = [i for i, runs in enumerate(sequence) if any(c for _, c in runs)]
    last_tower = changes[-1] if changes else -1
    m = plan.mask.masking
    side = tower_side_mm(
        (m.host_purge_volume_mm3, m.purge_volume_mm3), np.asarray(layers.height_mm)
    )
    square = _tower_square(placed, side, printer, settings, name) if changes else Polygon()
    nozzle = printer.nozzle_diameter_mm
    width = settings.width_mm(nozzle)
    beads = (settings.min_bead_mm(nozzle), settings.max_bead_mm(nozzle), nozzle)
    mask_width = mask_settings.width_mm(nozzle)
    mask_beads = (mask_settings.min_bead_mm(nozzle), mask_settings.max_bead_mm(nozzle), nozzle)
    n = len(regions)
    tower_regs = [
        LayerRegions(r.index, r.top_z_mm, r.height_mm, (square,), square, square, square)
        for r in regions[: last_tower + 1]
    ]
    split = [_restricted(r, a) for r, a in zip(regions, t0, strict=True)] + [
        _restricted(r, a) for r, a in zip(regions, t1, strict=True)
    ]
    plans = plan_islands(split[:n] + tower_regs, settings, width, beads, threads, progress)
    mask_plans = plan_islands(split[n:], mask_settings, mask_width, mask_beads, threads, progress)
    part_plans: list[list[list[IslandPlan]]] = [plans[:n], mask_plans]
    tower_plans = plans[n:]
    lost = left_out(
        [
            (reg.index, reg.height_mm, shapely.union_all([p.lost for p in plan_]))
            for tool in (0, 1)
            for reg, plan_ in zip(split[tool * n : (tool + 1) * n], part_plans[tool], strict=True)
            if any(not p.lost.is_empty for p in plan_)
        ],
        beads[0],
        float(placed.volume),
    )
    if lost is not None and strict:
        raise PrintabilityError(f"{lost.warning(name)} (refused: strict)", field="strict")
    position = prime_line_mm(settings)[-1] if settings.prime_length_mm > 0 else np.zeros(2)
    out_layers: list[MaskedLayer] = []
    for i, reg in enumerate(regions):
        runs: list[ToolRun] = []
        for k, (tool, change) in enumerate(sequence[i]):
            tower = None
            if i <= last_tower and (change or (k == 0 and not any(c for _, c in sequence[i]))):
                tower = _ordered(tower_regs[i], tower_plans[i], settings, width, position)
                position = tower.paths[-1].end if tower.paths else position
            reg_t = split[tool * n + i]
            w_t = mask_width if tool == 1 else width
            lp = _ordered(reg_t, part_plans[tool][i], settings, w_t, position)
            position = lp.paths[-1].end if lp.paths else position
            runs.append(ToolRun(tool, change, tower, lp))
        if i <= last_tower and not runs:  # nothing of the part here, but the tower must rise
            tower = _ordered(tower_regs[i], tower_plans[i], settings, width, position)
            position = tower.paths[-1].end if tower.paths else position
            empty = LayerPaths(reg.index, reg.top_z_mm, reg.height_mm, (), (), ())
            runs.append(ToolRun(0, False, tower, empty))
        out_layers.append(
            MaskedLayer(reg.index, reg.top_z_mm, reg.height_mm, tuple(runs), t1[i], sections[i])
        )
        report(progress, i + 1, n, "ordering paths")
    if not any(r.paths.paths for layer in out_layers for r in layer.runs):
        raise PrintabilityError(f"part {name} has nothing to print")
    program = write_two_tool_program(
        out_layers, name, (material, mask), plan, printer, settings, lost
    )
    return MaskedSliceResult(
        name=name,
        gcode=program.gcode,
        layers=tuple(out_layers),
        plan=plan,
        materials=(material, mask),
        solid=placed,
        offset_mm=offset,
        tower=square,
        extruded_volume_mm3=program.part_volume_mm3,
        tower_volume_mm3=program.tower_volume_mm3,
        filament_mm=program.filament_mm,
        settings=settings,
        left_out=lost,
    )


def _ordered(
    reg: LayerRegions,
    plans: list[IslandPlan],
    settings: SliceSettings,
    width: float,
    position: NDArray[np.float64],
) -> LayerPaths:
    lp = order_layer(reg, plans, settings, width, position)
    paths = tuple(p.without_short_segments(MIN_SEGMENT_MM) for p in lp.paths)
    return LayerPaths(lp.index, lp.top_z_mm, lp.height_mm, paths, lp.travels, lp.hops)
