"""Stage 6, export: the whole program from ordered layer paths.

Start: state the firmware limits the print needs; heat the bed and wait, then the nozzle and
wait, fan off, and only then home and move. A prime line at the bed's front-left edge, slowed
like every bead. Layers: Z up, travel (routed, or lifted), beads. End: lift, heaters, motors.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from operator import attrgetter
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from ipmcfab import __version__
from ipmcfab.slicer.dialects import dialect
from ipmcfab.slicer.feeds import limited_speed_mm_s
from ipmcfab.slicer.flow import bead_area_mm2, filament_area_mm2
from ipmcfab.slicer.leftout import LeftOut
from ipmcfab.slicer.paths import ROLES, ExtrusionPath, LayerPaths
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.slicer.writer import GcodeWriter, Route, Travels
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer
from ipmcfab.specs.printing import PrintProperties

__all__ = [
    "ProgramOutput",
    "ProgramWriter",
    "write_program",
    "write_layer_paths",
    "LayerMoves",
    "WrittenLayers",
    "write_layers",
    "prime_line_mm",
    "Z_SPEED_MM_S",
    "RETRACT_MIN_MM",
    "BATCH_MOVES",
]

T = TypeVar("T")  # what _LastTwo keeps
#: Position of each role in :data:`ROLES`.
ROLE_INDEX = {r: i for i, r in enumerate(ROLES)}
#: Z moves (mm/s). assumption: a lead-screw Z axis is slow; 5 mm/s suits most.
Z_SPEED_MM_S = 5.0
#: Shortest travel that retracts, when the material retracts at all (mm). assumption: as
#: PrusaSlicer's default ``retract_before_travel`` of 2 mm.
RETRACT_MIN_MM = 2.0
#: Moves formatted at once by :class:`ProgramWriter` (a batch of layers). assumption: big
#: enough that setting up the formatting costs little per line, small enough that the batch's
#: byte matrix (about 60 bytes a line) stays a few MB.
BATCH_MOVES = 50_000
#: Lift after the last layer (mm). assumption: clears the part for removal.
END_LIFT_MM = 10.0


@dataclass(frozen=True)
class ProgramOutput:
    """The G-code text and what it deposits.

    filament_mm : filament the file pushes, prime line included (mm).
    part_volume_mm3 : melt laid into the part, prime line excluded (mm^3).
    max_flow_mm3_s : highest melt flow of any extruding move (mm^3/s).
    length_mm : path laid per role in the layers, the prime line not counted (mm).
    travel_mm : travel between the layers' paths (mm).
    """

    gcode: str
    filament_mm: float
    part_volume_mm3: float
    max_flow_mm3_s: float
    length_mm: dict[str, float]
    travel_mm: float


@dataclass(frozen=True)
class LayerMoves:
    """Every extruding move of a layer's paths, in order (:meth:`_Emitter.moves`).

    xy (n, 2) : each move's target (mm). e_mm (n,) : its filament (mm). speed_mm_s (n,) : its
    speed. starts (paths,) : the index of each path's first move. roles (paths,) : each
    path's role, its index in ROLES.
    """

    xy: NDArray[np.float64]
    e_mm: NDArray[np.float64]
    speed_mm_s: NDArray[np.float64]
    starts: NDArray[np.int64]
    roles: NDArray[np.int64]

    def of_path(self, k: int) -> slice:
        """The moves of path ``k``."""
        stop = int(self.starts[k + 1]) if k + 1 < len(self.starts) else len(self.e_mm)
        return slice(int(self.starts[k]), stop)


_POINTS, _WIDTHS, _ROLE = attrgetter("points"), attrgetter("widths"), attrgetter("role")


def prime_line_mm(settings: SliceSettings) -> NDArray[np.float64]:
    """(2, 2) start and end of the prime line: along Y at the bed's left margin."""
    m = settings.bed_margin_mm
    return np.array([[m, m], [m, m + settings.prime_length_mm]])


class _LastTwo(Generic[T]):
    """The last two results of a computation on a layer's paths, found again by the identity
    of the objects it took (kept alive here, so that no other object takes their id): the
    pipeline gives a layer that repeats an earlier one (a prism's every second
    layer) the very same tuples."""

    def __init__(self) -> None:
        self._items: list[tuple[tuple[int, ...], tuple[object, ...], T]] = []

    def find(self, objects: tuple[object, ...]) -> T | None:
        key = tuple(map(id, objects))
        for k, _, result in self._items:
            if k == key:
                return result
        return None

    def keep(self, objects: tuple[object, ...], result: T) -> None:
        self._items = [*self._items[-1:], (tuple(map(id, objects)), objects, result)]


#: A layer's paths as arrays: every point (mm), every segment's width (mm), each path's point
#: count and role (its index in ROLES).
_PathArrays = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]
#: A layer's travels as arrays: every route's points (mm), each route's point count, length
#: (mm) and whether it is lifted.
_RouteArrays = tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64], NDArray[np.bool_]]


class _Emitter:
    """Turns paths into moves on a writer; keeps the speed limits and the statistics."""

    def __init__(self, w: GcodeWriter, material: Material, printer: Printer) -> None:
        self.w = w
        self.p = material.printing
        self.fil_d = printer.filament_diameter_mm
        self.fil_area = filament_area_mm2(printer.filament_diameter_mm)
        self.max_flow = 0.0
        self.volume = 0.0
        self.length_mm: dict[str, float] = {r: 0.0 for r in ROLES}
        self.travel_mm = 0.0
        self.z_max = printer.build_z_mm
        self._paths: _LastTwo[_PathArrays] = _LastTwo()
        self._routes: _LastTwo[_RouteArrays] = _LastTwo()

    def _path_arrays(self, paths: Sequence[ExtrusionPath]) -> _PathArrays:
        """``paths`` as arrays (the per-path work, done once for a layer that repeats)."""
        found = self._paths.find((paths,))
        if found is None:
            each = list(map(_POINTS, paths))
            found = (
                np.concatenate(each),
                np.concatenate(list(map(_WIDTHS, paths))),
                np.fromiter(map(len, each), dtype=np.int64, count=len(paths)),
                np.fromiter(
                    map(ROLE_INDEX.__getitem__, map(_ROLE, paths)),
                    dtype=np.int64,
                    count=len(paths),
                ),
            )
            self._paths.keep((paths,), found)
        return found

    def moves(
        self, paths: Sequence[ExtrusionPath], height_mm: float, nominal_mm_s: float
    ) -> LayerMoves:
        """Every move of ``paths`` (at least one); adds the melt to ``volume`` and the paths
        to ``length_mm``."""
        return self.moves_of([(self._path_arrays(paths), height_mm, nominal_mm_s)])

    def moves_of(self, layers: Sequence[tuple[_PathArrays, float, float]]) -> LayerMoves:
        """Every move of consecutive layers, each (its paths, at least one, as
        :meth:`_path_arrays`; height mm; nominal speed mm/s), computed at once (per path or
        per layer, numpy's overhead would outweigh the work); adds each layer's melt to
        ``volume`` and its paths to ``length_mm``, a layer at a time."""
        arrays = [a for a, _, _ in layers]
        points, widths, counts, roles = (np.concatenate([a[i] for a in arrays]) for i in range(4))
        # a path's first point is where the travel ends, each other a move's target
        firsts = np.cumsum(counts) - counts
        target = np.ones(len(points), dtype=bool)
        target[firsts] = False
        step = np.diff(points, axis=0)[target[1:]]
        lengths = np.hypot(step[:, 0], step[:, 1])
        sizes = np.array([len(a[1]) for a in arrays])
        height = np.repeat([h for _, h, _ in layers], sizes)
        area = bead_area_mm2(widths, height)
        # limited_speed_mm_s is min(nominal, the limits): the limits alone, then each layer's
        speed = np.minimum(
            np.repeat([v for _, _, v in layers], sizes),
            limited_speed_mm_s(area, math.inf, self.p, self.fil_d),
        )
        melt = lengths * area * self.p.extrusion_multiplier
        self.max_flow = max(
            self.max_flow, float(np.max(area * speed * self.p.extrusion_multiplier))
        )
        starts = firsts - np.arange(len(counts))
        paths_each = np.array([len(a[2]) for a in arrays])
        layer = np.repeat(np.arange(len(layers)), paths_each)
        laid = np.bincount(
            layer * len(ROLES) + roles,
            np.add.reduceat(lengths, starts),
            minlength=len(layers) * len(ROLES),
        ).reshape(len(layers), len(ROLES))
        ends = np.cumsum(sizes).tolist()
        for a, b, mm in zip([0, *ends[:-1]], ends, laid.tolist(), strict=True):
            self.volume += float(melt[a:b].sum())
            for r, add in zip(ROLES, mm, strict=True):
                self.length_mm[r] += add
        return LayerMoves(points[target], melt / self.fil_area, speed, starts, roles)

    def path(self, path: ExtrusionPath, height_mm: float, nominal_mm_s: float) -> float:
        area = bead_area_mm2(path.widths, height_mm)
        speed = limited_speed_mm_s(area, nominal_mm_s, self.p, self.fil_d)
        lengths = path.lengths_mm
        melt = lengths * area * self.p.extrusion_multiplier
        e = melt / self.fil_area
        self.max_flow = max(
            self.max_flow, float(np.max(area * speed * self.p.extrusion_multiplier))
        )
        self.w.extrude(path.points[1:], e, speed)
        self.volume += float(melt.sum())
        return float(melt.sum())

    def _route_arrays(self, lp: LayerPaths) -> _RouteArrays:
        """The travels of ``lp`` as arrays (done once for a layer that repeats)."""
        found = self._routes.find((lp.travels, lp.hops))
        if found is None:
            routes = lp.travels
            points = np.concatenate(routes)
            counts = np.fromiter(map(len, routes), dtype=np.int64, count=len(routes))
            ends = np.cumsum(counts)
            # Each leg as math.dist has it (np.hypot may differ in the last bit, and the
            # length decides what is written), a route of more legs their sum as Python adds
            # them.
            inside = np.ones(len(points) - 1, dtype=bool)
            inside[ends[:-1] - 1] = False  # from one route's end to the next one's start
            step = np.diff(points, axis=0)[inside]
            leg = list(map(math.hypot, step[:, 0].tolist(), step[:, 1].tolist()))
            first = np.cumsum(counts - 1) - (counts - 1)  # each route's first leg
            length = np.array([*leg, 0.0])[first]
            for k in np.flatnonzero(counts != 2).tolist():
                length[k] = sum(leg[first[k] : first[k] + counts[k] - 1])
            hops = np.fromiter(lp.hops, dtype=bool, count=len(lp.hops))
            found = (points, counts, length, hops)
            self._routes.keep((lp.travels, lp.hops), found)
        return found

    def travels(
        self,
        lp: LayerPaths,
        roles: NDArray[np.int64],
        z: float,
        hop_mm: float,
        role: str | None,
        before: Mapping[int, str],
    ) -> Travels:
        """How the writer reaches each path of ``lp``, at height ``z``
        (:meth:`travels_of`)."""
        return self.travels_of([(lp, z)], roles, hop_mm, role, before, levels=False)

    def travels_of(
        self,
        layers: Sequence[tuple[LayerPaths, float]],
        roles: NDArray[np.int64],
        hop_mm: float,
        role: str | None,
        before: Mapping[int, str],
        levels: bool,
    ) -> Travels:
        """How the writer reaches each path of consecutive layers, each (paths, height mm)
        with ``roles`` the roles of all their paths (indices in ROLES); adds the routes to
        ``travel_mm``.

        A travel shorter than 1e-6 mm writes nothing; one of at least :data:`RETRACT_MIN_MM`
        pulls the filament back when the material retracts; a hop (``lp.hops``) is lifted by
        ``hop_mm`` (within the build volume); the rest are a ``G0`` to each point after the
        route's start. A ``;TYPE:`` goes after the travel where the role (``role``, or each
        path's own when None) changes and at each layer's first path; ``before[k]`` before
        path ``k``'s travel (over all the layers' paths). levels : each layer's first travel
        moves Z to the layer's height first.
        """
        arrays = [self._route_arrays(lp) for lp, _ in layers]
        points, counts, length, hops = (np.concatenate([a[i] for a in arrays]) for i in range(4))
        routes = [r for lp, _ in layers for r in lp.travels]
        ends = np.cumsum(counts)
        self.travel_mm = float(np.cumsum(np.concatenate(([self.travel_mm], length)))[-1])
        moving = length >= 1e-6
        retract = moving & (length >= RETRACT_MIN_MM) & (self.p.retract_length_mm > 0)
        lift = moving & hops & (hop_mm > 0)
        plain = moving & ~retract & ~lift
        paths_each = [len(a[1]) for a in arrays]
        heads = np.cumsum(paths_each) - paths_each  # each layer's first path
        z = np.repeat([height for _, height in layers], paths_each).tolist()  # each path's
        pulled = (self.p.retract_length_mm, self.p.retract_speed_mm_s)
        special = {
            k: Route(
                routes[k][1:].tolist(),
                (min(z[k] + hop_mm, self.z_max), z[k]) if lift[k] else None,  # in the build
                pulled if retract[k] else None,
            )
            for k in np.flatnonzero(retract | lift).tolist()
        }
        if levels:  # a layer's first travel: to its height first
            for k in heads.tolist():
                was = special.get(k, Route(routes[k][1:].tolist() if plain[k] else []))
                special[k] = Route(was.legs, was.lift, was.retract, z[k])
            plain[heads] = False
        taken = np.repeat(plain, counts)
        taken[ends - counts] = False  # a route's start is where the nozzle is
        new = np.zeros(len(roles), dtype=bool)
        new[heads] = True
        if not role:
            new[1:] |= roles[1:] != roles[:-1]
        changes = np.flatnonzero(new).tolist()
        names = [role] * len(changes) if role else [ROLES[i] for i in roles[changes].tolist()]
        return Travels(
            np.where(plain, counts - 1, 0),
            points[taken],
            self.p.travel_speed_mm_s,
            Z_SPEED_MM_S,
            special,
            before,
            {k: f";TYPE:{name}" for k, name in zip(changes, names, strict=True)},
        )


def write_layer_paths(
    em: _Emitter,
    lp: LayerPaths,
    moves: LayerMoves,
    z: float,
    hop_mm: float,
    role: str | None = None,
    before: Mapping[int, str] | None = None,
) -> None:
    """Write the travel to each path of ``lp`` (at least one) and its moves (``em.moves``).

    role : one ``;TYPE:`` for all the paths (a purge tower), or each path's own (None).
    before : {k: line} written before path ``k``'s travel (a preheat).
    """
    travels = em.travels(lp, moves.roles, z, hop_mm, role, before or {})
    em.w.extrude_paths(moves.xy, moves.e_mm, moves.speed_mm_s, moves.starts, travels)


def _header(
    w: GcodeWriter,
    part: str,
    material: Material,
    printer: Printer,
    s: SliceSettings,
    flavor: str,
    n_layers: int,
    lost: LeftOut | None,
) -> None:
    d = dialect(flavor)
    p = material.printing
    w.comment(f" generated by ipmcfab {__version__}")
    w.comment(
        f" part: {part}; material: {material.name}; printer: {printer.name}; flavor: {d.firmware}"
    )
    w.comment(
        f" firmware limits: this print holds the nozzle at {p.nozzle_temp_c:g} C and the bed at "
        f"{p.bed_temp_c:g} C; "
        + d.limits.format(
            nozzle_overshoot_c=p.nozzle_temp_c + 15, bed_overshoot_c=p.bed_temp_c + 10
        )
    )
    write_settings_comments(w, s, printer, p, n_layers)
    if lost is not None:
        w.comment(f" warning: {lost.warning(part)}")
        for key, text in lost.header():
            w.comment(f" {key} = {text}")


def write_settings_comments(
    w: GcodeWriter,
    s: SliceSettings,
    printer: Printer,
    p: PrintProperties,
    n_layers: int,
    extra: tuple[tuple[str, float], ...] = (),
) -> None:
    """The header's ``; key = value`` lines (the settings and limits gcode-info reads back);
    ``p`` is the T0 material's printing properties, ``extra`` lines follow them."""
    for key, value in (
        ("layer_height_mm", s.layer_height_mm),
        ("first_layer_height_mm", s.first_layer_mm()),
        ("extrusion_width_mm", s.width_mm(printer.nozzle_diameter_mm)),
        ("layers", n_layers),
        ("filament_diameter_mm", printer.filament_diameter_mm),
        ("density_g_cm3", p.density_g_cm3),
        ("extrusion_multiplier", p.extrusion_multiplier),
        ("max_volumetric_flow_mm3_s", p.max_volumetric_flow_mm3_s),
        ("max_filament_feed_mm_s", p.max_filament_feed_mm_s),
        *extra,
    ):
        w.comment(f" {key} = {value:g}")


class _Layers:
    """Consecutive layers written on an emitter's writer in batches of about
    :data:`BATCH_MOVES` moves (formatting a line costs far less than setting up the formatting
    of a batch); :meth:`flush` writes the last batch."""

    def __init__(self, em: _Emitter, printing: PrintProperties, z_hop_mm: float) -> None:
        self.em, self.p, self.z_hop_mm = em, printing, z_hop_mm
        self._pending: list[tuple[LayerPaths, _PathArrays]] = []
        self._pending_moves = 0

    def add(self, layer: LayerPaths) -> None:
        """Add the next layer (printer coordinates, mm)."""
        if layer.paths:
            arrays = self.em._path_arrays(layer.paths)
            self._pending.append((layer, arrays))
            self._pending_moves += len(arrays[1])
            if self._pending_moves >= BATCH_MOVES:
                self.flush()
        else:
            self.flush()
            self.em.w.raw(_head(layer))
            self.em.w.move_z(float(layer.top_z_mm), Z_SPEED_MM_S)

    def flush(self) -> None:
        """Write the layers added and not yet written."""
        if not self._pending:
            return
        p, em = self.p, self.em
        layers = [lp for lp, _ in self._pending]
        moves = em.moves_of(
            [
                (
                    arrays,
                    lp.height_mm,
                    p.first_layer_speed_mm_s if lp.index == 0 else p.print_speed_mm_s,
                )
                for lp, arrays in self._pending
            ]
        )
        heads = np.cumsum([len(lp.paths) for lp in layers]) - [len(lp.paths) for lp in layers]
        travels = em.travels_of(
            [(lp, float(lp.top_z_mm)) for lp in layers],
            moves.roles,
            self.z_hop_mm,
            None,
            {k: _head(lp) for k, lp in zip(heads.tolist(), layers, strict=True)},
            levels=True,
        )
        em.w.extrude_paths(moves.xy, moves.e_mm, moves.speed_mm_s, moves.starts, travels)
        self._pending, self._pending_moves = [], 0


def _head(layer: LayerPaths) -> str:
    """The comment lines that start a layer."""
    z = float(layer.top_z_mm)
    return f";LAYER:{layer.index}\n;Z:{z:.4f} HEIGHT:{layer.height_mm:.4f}"


@dataclass(frozen=True)
class WrittenLayers:
    """Consecutive layers written on their own (:func:`write_layers`), to go after a
    program's other layers (:meth:`ProgramWriter.follow`): their lines start with ``G92 E0``
    and write every feed and height they need, so they do not depend on what comes before.

    writer : their lines, and where they leave E, F and Z. layers, paths : how many of each.
    top_z_mm : the last layer's top (mm). volume_mm3 : melt laid (mm^3). max_flow_mm3_s,
    length_mm, travel_mm : as :class:`ProgramOutput`'s, over these layers.
    """

    writer: GcodeWriter
    layers: int
    paths: int
    top_z_mm: float | None
    volume_mm3: float
    max_flow_mm3_s: float
    length_mm: dict[str, float]
    travel_mm: float


def write_layers(
    layers: Sequence[LayerPaths], material: Material, printer: Printer, settings: SliceSettings
) -> WrittenLayers:
    """``layers`` (printer coordinates, mm) written on their own, to follow other layers of a
    program; in another process, too (the result pickles)."""
    w = GcodeWriter(relative_e=settings.relative_e)
    w.restart()
    em = _Emitter(w, material, printer)
    block = _Layers(em, material.printing, settings.z_hop_mm)
    for layer in layers:
        block.add(layer)
    block.flush()
    return WrittenLayers(
        w,
        len(layers),
        sum(len(lp.paths) for lp in layers),
        float(layers[-1].top_z_mm) if layers else None,
        em.volume,
        em.max_flow,
        dict(em.length_mm),
        em.travel_mm,
    )


class ProgramWriter:
    """Writes a program layer by layer (formatted in batches of layers); the header, which
    states the layer count and what was left out, is put in front when the program is
    finished.

    first_layer : (top z, height) of the first layer (mm), where the prime line is laid.
    """

    def __init__(
        self,
        part_name: str,
        material: Material,
        printer: Printer,
        settings: SliceSettings,
        first_layer: tuple[float, float],
    ) -> None:
        self.part_name, self.material, self.printer, self.settings = (
            part_name,
            material,
            printer,
            settings,
        )
        self.flavor = settings.flavor or printer.flavor
        self.layers = 0
        self.paths = 0
        self.top_z_mm = first_layer[0]
        p = material.printing
        w = self.w = GcodeWriter(relative_e=settings.relative_e)
        self.em = _Emitter(w, material, printer)
        self._block = _Layers(self.em, p, settings.z_hop_mm)
        w.raw("G21", "millimetres")
        w.raw("G90", "absolute XYZ")
        w.extrusion_mode()
        w.raw(dialect(self.flavor).fan_off, "fan off: the precursor needs heat, not cooling")
        w.raw(f"M140 S{p.bed_temp_c:g}", "bed first")
        w.raw(f"M190 S{p.bed_temp_c:g}", "wait for the bed")
        w.raw(f"M104 S{p.nozzle_temp_c:g}", "then the nozzle")
        w.raw(f"M109 S{p.nozzle_temp_c:g}", "wait for the nozzle")
        w.raw("G28", "home only once both are hot")
        w.reset_e()
        if settings.prime_length_mm > 0:
            z0, h0 = first_layer
            line = prime_line_mm(settings)
            w.comment("TYPE:prime")
            w.move_z(z0, Z_SPEED_MM_S)
            w.travel(float(line[0, 0]), float(line[0, 1]), p.travel_speed_mm_s)
            width = settings.width_mm(printer.nozzle_diameter_mm)
            prime = ExtrusionPath(line, np.array([width]), "external_perimeter")
            self.em.path(prime, h0, p.first_layer_speed_mm_s)
        self.prime_volume = self.em.volume

    def layer(self, layer: LayerPaths) -> None:
        """Add the next layer (printer coordinates, mm); it is written in a batch of layers
        (:class:`_Layers`), the last batch by :meth:`finish`."""
        self._block.add(layer)
        self.layers += 1
        self.paths += len(layer.paths)
        self.top_z_mm = float(layer.top_z_mm)

    def flush(self) -> None:
        """Write the layers added and not yet written (or leave it to :meth:`follow` or
        :meth:`finish`)."""
        self._block.flush()

    def follow(self, written: WrittenLayers) -> None:
        """Add the next layers, written on their own (:func:`write_layers`)."""
        self._block.flush()
        self.w.extend(written.writer)
        em = self.em
        em.volume += written.volume_mm3
        em.max_flow = max(em.max_flow, written.max_flow_mm3_s)
        for role, mm in written.length_mm.items():
            em.length_mm[role] += mm
        em.travel_mm += written.travel_mm
        self.layers += written.layers
        self.paths += written.paths
        if written.top_z_mm is not None:
            self.top_z_mm = written.top_z_mm

    def finish(self, lost: LeftOut | None = None) -> ProgramOutput:
        """The whole program: the header, the layers written, the end.

        lost : features left out, stated in the header for a reader of the file.
        """
        self._block.flush()
        w, d = self.w, dialect(self.flavor)
        w.comment("TYPE:end")
        w.move_z(min(self.top_z_mm + END_LIFT_MM, self.printer.build_z_mm), Z_SPEED_MM_S)
        for command in d.heaters_off:
            w.raw(command, "heaters off")
        w.raw(d.fan_off, "fan off")
        w.raw(d.motors_off, "motors off")
        head = GcodeWriter()
        _header(
            head,
            self.part_name,
            self.material,
            self.printer,
            self.settings,
            self.flavor,
            self.layers,
            lost,
        )
        em = self.em
        return ProgramOutput(
            head.text() + w.text(),
            w.filament_mm,
            em.volume - self.prime_volume,
            em.max_flow,
            dict(em.length_mm),
            em.travel_mm,
        )


def write_program(
    layers: Sequence[LayerPaths],
    part_name: str,
    material: Material,
    printer: Printer,
    settings: SliceSettings,
    lost: LeftOut | None = None,
) -> ProgramOutput:
    """Write the full program for ``layers`` (already in printer coordinates, mm).

    lost : features left out, stated in the header for a reader of the file.
    """
    first = (
        (float(layers[0].top_z_mm), float(layers[0].height_mm))
        if layers
        else (settings.first_layer_mm(), settings.first_layer_mm())
    )
    program = ProgramWriter(part_name, material, printer, settings, first)
    for layer in layers:
        program.layer(layer)
    return program.finish(lost)
