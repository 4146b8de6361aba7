"""The slicer as named stages: place, layers, regions, toolpaths, program.

Each stage takes the previous stage's output: :func:`slice_layers` (mesh -> sections),
:func:`layer_regions` (sections -> islands, top/bottom), :func:`plan_islands` (islands ->
loops, gap fill, infill), :func:`order_layer` (those -> ordered beads and travel) and
:class:`ProgramWriter` (paths -> G-code). Each layer is entered where the one below ended;
a big part's layers are planned, ordered and written in two halves
(:mod:`~ipmcfab.slicer.halves`), the second entered from the start position, like the first
layer, and written as lines of its own, whether or not a child process did it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ipmcfab.errors import MeshError, PrintabilityError
from ipmcfab.geometry.part import Part
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.slicer.budget import check_budget
from ipmcfab.slicer.halves import (
    Forked,
    JoinedLayers,
    Packed,
    can_fork,
    pack_layers,
    split_layer,
)
from ipmcfab.slicer.layers import slice_layers
from ipmcfab.slicer.leftout import LeftOut, left_out
from ipmcfab.slicer.meshes import SolidMesh
from ipmcfab.slicer.paths import LayerPaths
from ipmcfab.slicer.program import ProgramWriter, WrittenLayers, prime_line_mm, write_layers
from ipmcfab.slicer.regions import LayerRegions, layer_regions
from ipmcfab.slicer.settings import SliceSettings, check_compatible
from ipmcfab.slicer.toolpaths import order_layer, plan_islands, planning_threads
from ipmcfab.slicer.travel import GrownHoles
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer

if TYPE_CHECKING:
    import trimesh

__all__ = ["SliceResult", "SliceStats", "slice_part", "place_on_bed"]

#: Shortest segment written (mm); see ExtrusionPath.without_short_segments.
MIN_SEGMENT_MM = 0.1


@dataclass(frozen=True)
class SliceStats:
    """Facts about a slice.

    length_mm : extruded path length per role (mm).  travel_mm : travel length (mm).
    hops : lifted travels.  max_flow_mm3_s : highest melt flow of a move (mm^3/s).
    """

    layers: int
    length_mm: dict[str, float]
    travel_mm: float
    hops: int
    max_flow_mm3_s: float
    top_area_mm2: float
    bottom_area_mm2: float


@dataclass(frozen=True)
class SliceResult:
    """A sliced part.

    gcode : the program.  layers : ordered paths per layer (printer coordinates, mm).
    solid : the part as placed on the bed (mm), the geometry the G-code reproduces;
    ``mesh`` is the same as a trimesh (made on first use).
    offset_mm : (3,) translation from the input mesh to ``mesh``.
    extruded_volume_mm3 : melt laid into the part (prime line excluded).
    filament_mm : filament the whole file pushes (prime line included).
    left_out : features narrower than the minimum bead that got no bead (None when none);
        its :meth:`~ipmcfab.slicer.leftout.LeftOut.warning` is the line to show a person.
    """

    name: str
    gcode: str
    layers: Sequence[LayerPaths]
    solid: SolidMesh
    offset_mm: NDArray[np.float64]
    extruded_volume_mm3: float
    filament_mm: float
    stats: SliceStats
    settings: SliceSettings = field(repr=False)
    left_out: LeftOut | None = None

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The part as placed on the bed, as a trimesh (mm)."""
        return self.solid.to_trimesh()


def place_on_bed(
    mesh: trimesh.Trimesh, printer: Printer
) -> tuple[trimesh.Trimesh, NDArray[np.float64]]:
    """Return ``mesh`` moved to rest on z = 0 centred on the bed, and the offset (3,) used."""
    offset = _bed_offset(np.asarray(mesh.bounds), printer)
    placed = mesh.copy()
    placed.apply_translation(offset)
    return placed, offset


def _bed_offset(bounds: NDArray[np.float64], printer: Printer) -> NDArray[np.float64]:
    """(3,) translation that centres ``bounds`` (2, 3) on the bed, resting on z = 0."""
    lo, hi = bounds
    centre = np.array([printer.build_x_mm / 2, printer.build_y_mm / 2])
    return np.array([centre[0] - (lo[0] + hi[0]) / 2, centre[1] - (lo[1] + hi[1]) / 2, -lo[2]])


def _check_fits(mesh: SolidMesh, name: str, printer: Printer, settings: SliceSettings) -> None:
    size = mesh.extents
    limits = np.array([printer.build_x_mm, printer.build_y_mm, printer.build_z_mm])
    if np.any(size > limits):
        raise PrintabilityError(
            f"part {name} is {size[0]:.1f} x {size[1]:.1f} x {size[2]:.1f} mm, larger than the "
            f"{limits[0]:g} x {limits[1]:g} x {limits[2]:g} mm build volume of printer "
            f"{printer.name}: scale it down or use a larger printer"
        )
    if settings.prime_length_mm > 0:
        line = shapely.LineString(prime_line_mm(settings)).buffer(
            settings.width_mm(printer.nozzle_diameter_mm)
        )
        lo, hi = mesh.bounds
        box = shapely.box(lo[0], lo[1], hi[0], hi[1])
        if line.intersects(box):
            raise PrintabilityError(
                f"part {name} covers the prime line at x = {settings.bed_margin_mm} mm: "
                "set prime_length_mm = 0 or use a smaller part",
                field="prime_length_mm",
            )


#: Per layer with anything left out: (layer index, layer height mm, the area left out).
_Lost = list[tuple[int, float, BaseGeometry]]


def _plan_and_order(
    regions: Sequence[LayerRegions],
    settings: SliceSettings,
    width: float,
    beads: tuple[float, float, float],
    threads: int,
    position: NDArray[np.float64],
    progress: ProgressCallback | None,
    total_layers: int,
) -> tuple[list[LayerPaths], _Lost]:
    """The ordered paths of consecutive ``regions``, the first entered from ``position``, and
    what of them is left out."""
    plans = plan_islands(regions, settings, width, beads, threads, progress)
    lost = [
        (reg.index, reg.height_mm, shapely.union_all([p.lost for p in plan]))
        for reg, plan in zip(regions, plans, strict=True)
        if any(not p.lost.is_empty for p in plan)
    ]
    planned: list[LayerPaths] = []
    # A layer whose islands have the very plans of an earlier layer's, entered from the same
    # point, is ordered the same: a prism's layers repeat every second layer (the infill turns).
    ordered: dict[tuple[object, ...], LayerPaths] = {}
    holes = GrownHoles()
    for reg, plan in zip(regions, plans, strict=True):
        key = (*map(id, plan), np.asarray(position, dtype=float).tobytes())
        if key not in ordered:
            lp = order_layer(reg, plan, settings, width, position, holes)
            paths = tuple(p.without_short_segments(MIN_SEGMENT_MM) for p in lp.paths)
            ordered[key] = LayerPaths(
                lp.index, lp.top_z_mm, lp.height_mm, paths, lp.travels, lp.hops
            )
        same = ordered[key]
        lp = LayerPaths(reg.index, reg.top_z_mm, reg.height_mm, same.paths, same.travels, same.hops)
        planned.append(lp)
        if lp.paths:
            position = lp.paths[-1].end
        report(progress, reg.index + 1, total_layers, "ordering paths")
    return planned, lost


@dataclass(frozen=True)
class _SecondHalf:
    """The second half: its ordered layers (packed, from the child: :meth:`packed`), written
    on their own, what of them is left out, and how many of their travels are lifted."""

    layers: list[LayerPaths] | Packed
    written: WrittenLayers
    lost: _Lost
    hops: int

    def packed(self) -> _SecondHalf:
        """This half with its layers packed, to hand over to another process."""
        layers = self.layers
        return replace(self, layers=layers if isinstance(layers, dict) else pack_layers(layers))


def _hops(layers: Sequence[LayerPaths]) -> int:
    return sum(sum(lp.hops) for lp in layers)


def slice_part(
    part_or_mesh: Part | trimesh.Trimesh | SolidMesh,
    material: Material,
    printer: Printer,
    settings: SliceSettings | None = None,
    progress: ProgressCallback | None = None,
    threads: int | None = None,
    strict: bool = False,
) -> SliceResult:
    """Slice a part (or a bare watertight mesh, mm) into G-code for ``printer``.

    part_or_mesh : a Part, a trimesh, or a :class:`SolidMesh` (already known to be closed).

    threads : planning threads (default: the CPUs available, up to four); the G-code does not
    depend on it. strict : refuse a part with any feature narrower than the minimum bead
    instead of leaving that feature out (``SliceResult.left_out`` says what was).

    Raises :class:`MeshError` for a mesh that is not a closed solid, :class:`PrintabilityError`
    for a part that does not fit, has nothing wide enough to print, or (``strict``) has
    features left out, :class:`SliceError` for settings the material or printer cannot do,
    or a slice whose estimated size is beyond :data:`~ipmcfab.slicer.budget.MAX_MEMORY_BYTES`.
    Nothing is written to disk.
    """
    settings = settings or SliceSettings()
    if isinstance(part_or_mesh, SolidMesh):
        name, solid = part_or_mesh.name, part_or_mesh
    else:
        if isinstance(part_or_mesh, Part):
            name, mesh = part_or_mesh.name, part_or_mesh.mesh
        else:
            name, mesh = "mesh", part_or_mesh
        if not mesh.is_watertight or not mesh.is_volume:
            raise MeshError(
                f"mesh of {name} is not watertight (has holes or open edges): repair it"
            )
        solid = SolidMesh.from_trimesh(mesh, name)
    check_compatible(settings, material, printer)
    offset = _bed_offset(solid.bounds, printer)
    placed = solid.translated(offset)
    _check_fits(placed, name, printer, settings)
    check_budget(placed, settings, printer, name)
    layers = slice_layers(placed, settings.layer_height_mm, settings.first_layer_mm(), progress)
    threads = planning_threads() if threads is None else threads
    regions = layer_regions(layers, settings.solid_layers, settings.infill_density >= 1.0, threads)
    nozzle = printer.nozzle_diameter_mm
    width = settings.width_mm(nozzle)
    position = prime_line_mm(settings)[-1] if settings.prime_length_mm > 0 else np.zeros(2)
    beads = (settings.min_bead_mm(nozzle), settings.max_bead_mm(nozzle), nozzle)
    first = (
        (float(regions[0].top_z_mm), float(regions[0].height_mm))
        if regions
        else (settings.first_layer_mm(), settings.first_layer_mm())
    )
    split = split_layer(regions, width)
    halves = [regions] if split is None else [regions[:split], regions[split:]]
    fork = len(halves) == 2 and threads >= 2 and not strict and can_fork()
    each = max(1, threads // len(halves)) if fork else threads

    def half(k: int, report_to: ProgressCallback | None) -> tuple[list[LayerPaths], _Lost]:
        return _plan_and_order(
            halves[k], settings, width, beads, each, position, report_to, len(regions)
        )

    def second_half(report_to: ProgressCallback | None) -> _SecondHalf:
        rest, lost = half(1, report_to)
        return _SecondHalf(rest, write_layers(rest, material, printer, settings), lost, _hops(rest))

    program = ProgramWriter(name, material, printer, settings, first)
    # the child plans, orders and writes the second half while this process does the first
    later = Forked(lambda: second_half(None).packed()) if fork else None
    done: _SecondHalf | None = None
    try:
        planned, lost_layers = half(0, progress)
        if not strict:  # strict refuses before a layer is written
            for lp in planned:
                program.layer(lp)
            program.flush()
        if len(halves) == 2:  # the child's, or with no child done here the same way
            done = later.result() if later is not None else second_half(progress)
    finally:
        if later is not None:
            later.cancel()
    if done is not None:
        lost_layers += done.lost
    lost = left_out(lost_layers, beads[0], float(placed.volume))
    if lost is not None and strict:
        raise PrintabilityError(f"{lost.warning(name)} (refused: strict)", field="strict")
    if strict:
        for lp in planned:
            program.layer(lp)
    if done is not None:
        program.follow(done.written)
    if program.paths == 0:
        raise PrintabilityError(
            f"part {name} has nothing to print: every feature is narrower than the "
            f"{beads[0]:g} mm minimum bead (min_bead_width_mm)"
        )
    out = program.finish(lost)
    layer_paths = tuple(planned) if done is None else JoinedLayers(planned, done.layers)
    stats = SliceStats(
        layers=len(layer_paths),
        length_mm=out.length_mm,
        travel_mm=out.travel_mm,
        hops=_hops(planned) + (done.hops if done is not None else 0),
        max_flow_mm3_s=out.max_flow_mm3_s,
        top_area_mm2=float(sum(r.top.area for r in regions)),
        bottom_area_mm2=float(sum(r.bottom.area for r in regions)),
    )
    return SliceResult(
        name=name,
        gcode=out.gcode,
        layers=layer_paths,
        solid=placed,
        offset_mm=offset,
        extruded_volume_mm3=out.part_volume_mm3,
        filament_mm=out.filament_mm,
        stats=stats,
        settings=settings,
        left_out=lost,
    )
