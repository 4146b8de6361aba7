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
    "prime_line_mm",
    "Z_SPEED_MM_S",
    "RETRACT_MIN_MM",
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
    of the objects it took (kept alive here, so that no other object takes their id) and the
    values: the pipeline gives a layer that repeats an earlier one (a prism's every second
    layer) the very same tuples."""

    def __init__(self) -> None:
        self._items: list[tuple[tuple[object, ...], tuple[object, ...], T]] = []

    def find(self, objects: tuple[object, ...], values: tuple[object, ...]) -> T | None:
        key = (*map(id, objects), *values)
        for k, _, result in self._items:
            if k == key:
                return result
        return None

    def keep(self, objects: tuple[object, ...], values: tuple[object, ...], result: T) -> None:
        self._items = [*self._items[-1:], ((*map(id, objects), *values), objects, result)]


@dataclass(frozen=True)
class _TravelPlan:
    """The travels of a layer's paths apart from their height (:meth:`_Emitter.travels`):
    each route's length (mm), whether it retracts or is lifted (``special``: the paths where
    either), its plain legs (count and points), and the ``;TYPE:`` lines by path."""

    length: NDArray[np.float64]
    retract: NDArray[np.bool_]
    lift: NDArray[np.bool_]
    special: list[int]
    legs: NDArray[np.int64]
    legs_xy: NDArray[np.float64]
    after: dict[int, str]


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
        self._moves: _LastTwo[tuple[LayerMoves, float, float, list[float]]] = _LastTwo()
        self._plans: _LastTwo[_TravelPlan] = _LastTwo()

    def moves(
        self, paths: Sequence[ExtrusionPath], height_mm: float, nominal_mm_s: float
    ) -> LayerMoves:
        """Every move of ``paths`` (at least one), computed for the whole layer at once; adds
        the melt to ``volume`` and the paths to ``length_mm``."""
        found = self._moves.find((paths,), (height_mm, nominal_mm_s))
        if found is None:
            found = self._reckon(paths, height_mm, nominal_mm_s)
            self._moves.keep((paths,), (height_mm, nominal_mm_s), found)
        moves, melt_mm3, flow_mm3_s, laid = found
        self.volume += melt_mm3
        self.max_flow = max(self.max_flow, flow_mm3_s)
        for r, mm in zip(ROLES, laid, strict=True):
            self.length_mm[r] += mm
        return moves

    def _reckon(
        self, paths: Sequence[ExtrusionPath], height_mm: float, nominal_mm_s: float
    ) -> tuple[LayerMoves, float, float, list[float]]:
        """:meth:`moves`, their melt (mm^3), highest flow (mm^3/s) and length per role."""
        widths = np.concatenate(list(map(_WIDTHS, paths)))
        # The whole layer's points at once (per path, numpy's overhead would outweigh the work):
        # a path's first point is where the travel ends, each other a move's target.
        each = list(map(_POINTS, paths))
        points = np.concatenate(each)
        counts = np.fromiter(map(len, each), dtype=np.int64, count=len(paths))
        firsts = np.cumsum(counts) - counts
        target = np.ones(len(points), dtype=bool)
        target[firsts] = False
        step = np.diff(points, axis=0)[target[1:]]
        lengths = np.hypot(step[:, 0], step[:, 1])
        area = bead_area_mm2(widths, height_mm)
        speed = limited_speed_mm_s(area, nominal_mm_s, self.p, self.fil_d)
        melt = lengths * area * self.p.extrusion_multiplier
        flow = float(np.max(area * speed * self.p.extrusion_multiplier))
        starts = firsts - np.arange(len(paths))
        role = np.fromiter(
            map(ROLE_INDEX.__getitem__, map(_ROLE, paths)), dtype=np.int64, count=len(paths)
        )
        laid = np.bincount(role, np.add.reduceat(lengths, starts), minlength=len(ROLES))
        moves = LayerMoves(
            points[target], melt / self.fil_area, np.asarray(speed, dtype=float), starts, role
        )
        return moves, float(melt.sum()), flow, laid.tolist()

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

    def travels(
        self,
        lp: LayerPaths,
        roles: NDArray[np.int64],
        z: float,
        hop_mm: float,
        role: str | None,
        before: Mapping[int, str],
        level: float | None = None,
    ) -> Travels:
        """How the writer reaches each path of ``lp`` (of roles ``roles``, indices in ROLES)
        at height ``z``; adds the routes to ``travel_mm``.

        A travel shorter than 1e-6 mm writes nothing; one of at least :data:`RETRACT_MIN_MM`
        pulls the filament back when the material retracts; a hop (``lp.hops``) is lifted by
        ``hop_mm`` (within the build volume); the rest are a ``G0`` to each point after the
        route's start. A ``;TYPE:`` goes after the travel where the role (``role``, or each
        path's own when None) changes; ``before[k]`` before path ``k``'s travel. level : the
        layer's height, when the first travel moves Z there first (mm).
        """
        plan = self._plans.find((lp.travels, lp.hops, roles), (hop_mm, role))
        if plan is None:
            plan = self._plan(lp, roles, hop_mm, role)
            self._plans.keep((lp.travels, lp.hops, roles), (hop_mm, role), plan)
        self.travel_mm = float(np.cumsum(np.concatenate(([self.travel_mm], plan.length)))[-1])
        up = (min(z + hop_mm, self.z_max), z)  # stay in the build volume
        pulled = (self.p.retract_length_mm, self.p.retract_speed_mm_s)
        special = {
            k: Route(
                lp.travels[k][1:].tolist(),
                up if plan.lift[k] else None,
                pulled if plan.retract[k] else None,
            )
            for k in plan.special
        }
        legs, legs_xy = plan.legs, plan.legs_xy
        if level is not None:  # a layer's first travel: down to it first
            moving = plan.length[0] >= 1e-6
            first = special.get(0, Route(lp.travels[0][1:].tolist() if moving else []))
            special[0] = Route(first.legs, first.lift, first.retract, level)
            legs, legs_xy = np.concatenate(([0], legs[1:])), legs_xy[legs[0] :]
        return Travels(
            legs, legs_xy, self.p.travel_speed_mm_s, Z_SPEED_MM_S, special, before, plan.after
        )

    def _plan(
        self, lp: LayerPaths, roles: NDArray[np.int64], hop_mm: float, role: str | None
    ) -> _TravelPlan:
        """What of :meth:`travels` does not depend on the height."""
        routes = lp.travels
        counts = np.fromiter(map(len, routes), dtype=np.int64, count=len(routes))
        points = np.concatenate(routes)
        ends = np.cumsum(counts)
        # Each leg as math.dist has it (np.hypot may differ in the last bit, and the length
        # decides what is written), a route of more legs their sum as Python adds them.
        inside = np.ones(len(points) - 1, dtype=bool)
        inside[ends[:-1] - 1] = False  # from one route's end to the next one's start
        step = np.diff(points, axis=0)[inside]
        leg = list(map(math.hypot, step[:, 0].tolist(), step[:, 1].tolist()))
        first = np.cumsum(counts - 1) - (counts - 1)  # each route's first leg
        length = np.array([*leg, 0.0])[first]
        for k in np.flatnonzero(counts != 2).tolist():
            length[k] = sum(leg[first[k] : first[k] + counts[k] - 1])
        moving = length >= 1e-6
        retract = moving & (length >= RETRACT_MIN_MM) & (self.p.retract_length_mm > 0)
        lift = moving & np.fromiter(lp.hops, dtype=bool, count=len(lp.hops)) & (hop_mm > 0)
        plain = moving & ~retract & ~lift
        taken = np.repeat(plain, counts)
        taken[ends - counts] = False  # a route's start is where the nozzle is
        if role:
            changes, names = [0], [role]
        else:
            changes = [0, *(np.flatnonzero(roles[1:] != roles[:-1]) + 1).tolist()]
            names = [ROLES[i] for i in roles[changes].tolist()]
        after = {k: f";TYPE:{name}" for k, name in zip(changes, names, strict=True)}
        legs = np.where(plain, counts - 1, 0)
        special = np.flatnonzero(retract | lift).tolist()
        return _TravelPlan(length, retract, lift, special, legs, points[taken], after)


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
        self.top_z_mm = first_layer[0]
        p = material.printing
        w = self.w = GcodeWriter(relative_e=settings.relative_e)
        self.em = _Emitter(w, material, printer)
        self._pending: list[tuple[LayerMoves, Travels]] = []
        self._pending_moves = 0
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
        """Add the next layer (printer coordinates, mm).

        Layers are written in batches of about :data:`BATCH_MOVES` moves (formatting a line
        costs far less than setting up the formatting of a batch); :meth:`finish` writes the
        last batch.
        """
        w, em, p = self.w, self.em, self.material.printing
        z = float(layer.top_z_mm)
        speed = p.first_layer_speed_mm_s if layer.index == 0 else p.print_speed_mm_s
        head = f";LAYER:{layer.index}\n;Z:{z:.4f} HEIGHT:{layer.height_mm:.4f}"
        if layer.paths:
            moves = em.moves(layer.paths, layer.height_mm, speed)
            travels = em.travels(
                layer, moves.roles, z, self.settings.z_hop_mm, None, {0: head}, level=z
            )
            self._pending.append((moves, travels))
            self._pending_moves += len(moves.e_mm)
            if self._pending_moves >= BATCH_MOVES:
                self._flush()
        else:
            self._flush()
            w.raw(head)
            w.move_z(z, Z_SPEED_MM_S)
        self.layers += 1
        self.top_z_mm = z

    def _flush(self) -> None:
        """Write the layers added and not yet written."""
        if not self._pending:
            return
        moves = [m for m, _ in self._pending]
        sizes = np.array([len(m.e_mm) for m in moves])
        starts = np.concatenate(
            [m.starts + at for m, at in zip(moves, np.cumsum(sizes) - sizes, strict=True)]
        )
        self.w.extrude_paths(
            np.concatenate([m.xy for m in moves]),
            np.concatenate([m.e_mm for m in moves]),
            np.concatenate([m.speed_mm_s for m in moves]),
            starts,
            Travels.joined([t for _, t in self._pending]),
        )
        self._pending, self._pending_moves = [], 0

    def finish(self, lost: LeftOut | None = None) -> ProgramOutput:
        """The whole program: the header, the layers written, the end.

        lost : features left out, stated in the header for a reader of the file.
        """
        self._flush()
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
