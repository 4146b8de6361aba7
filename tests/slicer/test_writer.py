"""The writer's exact output, and E that never drifts from the requested filament."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from ipmcfab.slicer.feeds import limited_speed_mm_s
from ipmcfab.slicer.flow import bead_area_mm2, filament_area_mm2
from ipmcfab.slicer.paths import ROLES, ExtrusionPath, LayerPaths
from ipmcfab.slicer.program import BATCH_MOVES, Z_SPEED_MM_S, prime_line_mm
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.slicer.writer import GcodeWriter, Route, Travels
from ipmcfab.specs.materials import Material, load_material
from ipmcfab.specs.printer import Printer, load_printer


def test_relative_extrusion_lines_are_exact() -> None:
    w = GcodeWriter(relative_e=True)
    w.extrusion_mode()
    w.move_z(0.2, 5)
    w.move_z(0.2, 5)  # already there: nothing written
    w.travel(10, 20.5, 60)
    w.extrude([[11, 20.5], [12.25, 21]], [0.123456, 0.1], [10, 10])
    w.extrude([[13, 21]], [0.05], [8])
    pull = Travels(
        np.array([0]),
        np.zeros((0, 2)),
        60,
        Z_SPEED_MM_S,
        routes={0: Route([[20, 21]], None, (0.5, 20))},
    )
    w.extrude_paths(np.array([[21.0, 21.0]]), np.array([0.05]), np.array([8.0]), [0], pull)
    assert w.text().splitlines() == [
        "M83 ; relative E",
        "G92 E0",
        "G0 Z0.200 F300.000",
        "G0 X10.000 Y20.500 F3600.000",
        "G1 X11.000 Y20.500 E0.12346 F600.000",
        "G1 X12.250 Y21.000 E0.10000",
        "G1 X13.000 Y21.000 E0.05000 F480.000",
        "G1 E-0.50000 F1200.000",
        "G0 X20.000 Y21.000 F3600.000",
        "G1 E0.50000 F1200.000",
        "G1 X21.000 Y21.000 E0.05000 F480.000",
    ]


def test_absolute_extrusion_writes_running_totals() -> None:
    w = GcodeWriter(relative_e=False)
    w.extrusion_mode()
    w.extrude([[1, 0], [2, 0]], [0.333333, 0.333333], [5, 5])
    w.reset_e()
    w.extrude([[3, 0]], [0.1], [5])
    assert w.text().splitlines() == [
        "M82 ; absolute E",
        "G92 E0",
        "G1 X1.000 Y0.000 E0.33333 F300.000",
        "G1 X2.000 Y0.000 E0.66667",
        "G92 E0",
        "G1 X3.000 Y0.000 E0.10000",
    ]


@given(st.lists(st.floats(1e-6, 0.01), min_size=1, max_size=300))
def test_relative_e_sums_to_rounded_total(steps: list[float]) -> None:
    w = GcodeWriter(relative_e=True)
    xy = np.zeros((len(steps), 2))
    for i in range(0, len(steps), 7):  # several calls, as a layer's paths are written
        w.extrude(xy[i : i + 7], steps[i : i + 7], 10)
    written = sum(float(line.split("E")[1].split()[0]) for line in w.text().splitlines())
    # Each step is the difference of rounded totals, so the file's sum is the rounded total:
    # no drift however many steps, unlike rounding each step on its own.
    assert abs(written - round(sum(steps), 5)) < 1e-9 * len(steps) + 1e-9
    assert abs(w.filament_mm - sum(steps)) <= 5e-6 + 1e-12


# Values within a hair of a rounding tie, where a scaled product's own error could tip the
# rounding: the whole-array rounding must still round as Python does.
NEAR_TIES = st.builds(
    lambda k, d, eps: (k + 0.5) / 10**d + eps,
    st.integers(-(10**9), 10**9),
    st.sampled_from([3, 5]),
    st.sampled_from([0.0, 1e-17, -1e-17, 1e-13, -1e-13, 5e-12]),
)


@given(
    st.lists(st.floats(-1e5, 1e5, allow_nan=False) | NEAR_TIES, min_size=1, max_size=60),
    st.sampled_from([3, 5]),
)
def test_whole_array_rounding_is_pythons(values: list[float], decimals: int) -> None:
    from ipmcfab.slicer.writer import round_half_even

    got = round_half_even(np.array(values), decimals).tolist()
    assert got == [round(v, decimals) for v in values]


#: A path: its moves as (x, y, filament mm, speed mm/s); speeds from a short list so that
#: repeats, changes within a path and equal speeds across paths all occur.
MOVE = st.tuples(
    st.floats(0, 250),
    st.floats(0, 250),
    st.floats(0, 0.2) | NEAR_TIES.map(abs).filter(lambda e: e < 1),
    st.sampled_from([5.0, 10.0, 7.123456, 60.0]),
)


class Oracle:
    """The writer's rules written out line by line in plain floats, as the writer did before
    it wrote whole layers at once: the running E total in file order, each E the rounded
    total less the rounded total before it (M83) or the total (M82), a retraction's E the
    same; F (mm/min, rounded to 3 decimals) on any line where the feed changes; Z only
    where it changes."""

    def __init__(self, relative: bool, target: float, written: float, feed: float | None,
                 z: float | None) -> None:  # fmt: skip
        self.relative, self.target, self.written, self.feed, self.z = (
            relative, target, written, feed, z,
        )  # fmt: skip
        self.lines: list[str] = []
        self.before_restart = 0.0  # filament written before the last restart

    @property
    def filament(self) -> float:
        return self.before_restart + self.written

    def restart(self) -> None:
        """G92 E0, and nothing known of the feed or Z: as if a new file began here."""
        self.lines.append("G92 E0 ; E restarts: the lines from here were written on their own")
        self.before_restart += self.written
        self.target = self.written = 0.0
        self.feed = self.z = None

    def _f(self, speed_mm_s: float) -> str:
        f = round(speed_mm_s * 60.0, 3)
        if f == self.feed:
            return ""
        self.feed = f
        return f" F{f:.3f}"

    def g0(self, x: float, y: float, speed_mm_s: float) -> None:
        self.lines.append(f"G0 X{x:.3f} Y{y:.3f}{self._f(speed_mm_s)}")

    def g0_z(self, z: float, speed_mm_s: float) -> None:
        if round(z, 3) != self.z:
            self.z = round(z, 3)
            self.lines.append(f"G0 Z{self.z:.3f}{self._f(speed_mm_s)}")

    def e_only(self, e: float, speed_mm_s: float) -> None:
        self.target += e
        total = round(self.target, 5)
        value = total - self.written if self.relative else total
        self.written = total
        self.lines.append(f"G1 E{value:.5f}{self._f(speed_mm_s)}")

    def g1(self, x: float, y: float, e: float, speed_mm_s: float) -> None:
        self.target += e
        total = round(self.target, 5)
        value = (round(total - self.written, 5) if self.relative else total) or 0.0
        self.written = total
        self.lines.append(f"G1 X{x:.3f} Y{y:.3f} E{value:.5f}{self._f(speed_mm_s)}")


def oracle_of(w: GcodeWriter) -> Oracle:
    return Oracle(w._relative, w._target_e, w._written_e, w._feed, w._z)


@given(
    st.lists(st.lists(MOVE, min_size=1, max_size=6), min_size=1, max_size=12),
    st.booleans(),
    st.floats(0, 500),
    st.sampled_from([10.0, 60.0]),
)
def test_paths_at_once_write_what_path_by_path_writes(
    paths: list[list[tuple[float, float, float, float]]],
    relative: bool,
    start_e: float,
    travel_mm_s: float,
) -> None:
    """extrude_paths (a layer's moves reckoned at once, a plain travel of one leg before each
    path but the first) against the rule move by move, from an extruder that has already
    pushed ``start_e``; at 10 mm/s the travel often needs no F of its own."""
    many = GcodeWriter(relative_e=relative)
    many.extrude([[0, 0]], [start_e], [10])
    one = Oracle(relative, 0.0, 0.0, None, None)
    one.g1(0.0, 0.0, start_e, 10.0)
    for k, path in enumerate(paths):
        if k:
            one.g0(k, k, travel_mm_s)
        for x, y, e, v in path:
            one.g1(x, y, e, v)
    moves = [m for path in paths for m in path]
    starts = np.cumsum([0] + [len(p) for p in paths[:-1]])
    arr = np.array(moves, dtype=float).reshape(-1, 4)
    legs = np.array([0] + [1] * (len(paths) - 1))
    to = np.array([[k, k] for k in range(1, len(paths))], dtype=float).reshape(-1, 2)
    many.extrude_paths(
        arr[:, :2], arr[:, 2], arr[:, 3], starts, Travels(legs, to, travel_mm_s, Z_SPEED_MM_S)
    )
    assert many.text() == "\n".join(one.lines) + "\n"
    assert many.filament_mm == one.written
    # the state carries on alike
    many.extrude([[1, 1]], [0.01], [10])
    one.g1(1.0, 1.0, 0.01, 10.0)
    assert many.text() == "\n".join(one.lines) + "\n"


@given(
    st.lists(
        st.tuples(
            st.floats(-2e4, 2e4) | NEAR_TIES.filter(lambda v: abs(v) < 2e4),
            st.floats(-2e4, 2e4) | st.sampled_from([-0.0, -0.0004, 0.0005, 999.9995, -1e3]),
            st.floats(-50, 2e3) | NEAR_TIES.filter(lambda v: abs(v) < 2e3),
            st.floats(0.01, 500),
        ),
        min_size=1,
        max_size=40,
    ),
    st.booleans(),
)
def test_numbers_are_written_as_python_writes_them(
    moves: list[tuple[float, float, float, float]], relative: bool
) -> None:
    """The bulk formatting of X, Y, E and F against f-strings: signs (-0.000 included), ties,
    whole parts of several digit groups, E totals in the thousands."""
    w = GcodeWriter(relative_e=relative)
    one = Oracle(relative, 0.0, 0.0, None, None)
    arr = np.array(moves, dtype=float)
    w.extrude(arr[:, :2], arr[:, 2], arr[:, 3])
    for x, y, e, v in moves:
        one.g1(x, y, e, v)
    assert w.text() == "\n".join(one.lines) + "\n"


def test_no_travel_writes_nothing_and_keeps_the_feed() -> None:
    w = GcodeWriter()
    pts = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])
    legs = np.array([0, 0, 1])
    travels = Travels(legs, np.array([[5.0, 5.0]]), 10.0, Z_SPEED_MM_S, after={1: ";TYPE:x"})
    w.extrude_paths(pts, np.full(3, 0.1), np.array([10.0, 10.0, 10.0]), [0, 1, 2], travels)
    assert w.text().splitlines() == [
        "G1 X1.000 Y1.000 E0.10000 F600.000",
        ";TYPE:x",
        "G1 X2.000 Y1.000 E0.10000",
        "G0 X5.000 Y5.000",
        "G1 X3.000 Y1.000 E0.10000",
    ]


def synthetic_layer(
    index: int, z: float, data: st.DataObject, start: tuple[float, float]
) -> LayerPaths:
    """A layer of a few paths of random roles, reached by routes of one to three legs (or
    none: a path that starts where the last ended), some lifted."""
    n = data.draw(st.integers(1, 5))
    coord = st.floats(1.0, 150.0)
    paths, travels, hops = [], [], []
    at = start
    for _ in range(n):
        role = data.draw(st.sampled_from(ROLES))
        size = data.draw(st.integers(2, 5))
        pts = np.array([[data.draw(coord), data.draw(coord)] for _ in range(size)])
        kind = data.draw(st.sampled_from(["here", "leg", "legs", "short"]))
        if kind == "here":  # a travel of no length
            pts[0] = at
            route = np.array([at, at])
        elif kind == "short":  # under the retraction threshold
            pts[0] = (at[0] + 0.5, at[1])
            route = np.array([at, pts[0]])
        else:
            via = [[data.draw(coord), data.draw(coord)] for _ in range(2 if kind == "legs" else 0)]
            route = np.array([at, *via, pts[0]])
        widths = np.array([data.draw(st.floats(0.3, 0.6)) for _ in range(size - 1)])
        paths.append(ExtrusionPath(pts, widths, role))
        travels.append(route)
        hops.append(data.draw(st.booleans()))
        at = (float(pts[-1, 0]), float(pts[-1, 1]))
    return LayerPaths(index, z, 0.2, tuple(paths), tuple(travels), tuple(hops))


class PathByPath:
    """Each path's moves by the plain rule, path by path (independent of the emitter's
    arrays): bead area from width and height, speed held to the flow limits, melt = segment
    length x area x multiplier, E = melt over the filament's area. Keeps the statistics the
    emitter keeps, summed in the same order (a layer's melt as one array, its lengths per
    role from 0 in path order), so that they can be compared exactly."""

    def __init__(self, material: Material, printer: Printer, volume: float, flow: float) -> None:
        self.p, self.d = material.printing, printer.filament_diameter_mm
        self.fil_area = filament_area_mm2(self.d)
        self.volume, self.max_flow = volume, flow
        self.length_mm = {r: 0.0 for r in ROLES}

    def layer(
        self, paths: tuple[ExtrusionPath, ...], height_mm: float, nominal_mm_s: float
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per path: the moves' targets (k, 2), E (k,) and speeds (k,)."""
        m = self.p.extrusion_multiplier
        moves, melts = [], []
        laid = {r: 0.0 for r in ROLES}
        for path in paths:
            area = bead_area_mm2(path.widths, height_mm)
            speed = limited_speed_mm_s(area, nominal_mm_s, self.p, self.d)
            melt = path.lengths_mm * area * m
            self.max_flow = max(self.max_flow, float(np.max(area * speed * m)))
            laid[path.role] += float(np.add.reduceat(path.lengths_mm, [0])[0])
            melts.append(melt)
            moves.append((path.points[1:], melt / self.fil_area, speed))
        self.volume += float(np.concatenate(melts).sum())
        for r in ROLES:
            self.length_mm[r] += laid[r]
        return moves


def write_by_oracle(
    layers: list[LayerPaths],
    material: Material,
    printer: Printer,
    settings: SliceSettings,
    restart_at: int | None = None,
) -> tuple[str, float, tuple[float, float, dict[str, float], float]]:
    """The layers' lines (from the first ``;LAYER:`` to the end's lift) written travel by
    travel and move by move, the filament the file pushes, and the statistics reckoned a
    layer at a time (part volume, highest flow, length per role, travel length).

    restart_at : the layers from this one on are written as a file of their own would be
    (E, feed and Z restarted) and their statistics reckoned on their own, then added."""
    from ipmcfab.slicer.program import END_LIFT_MM, RETRACT_MIN_MM, ProgramWriter

    first = layers[0]
    program = ProgramWriter("o", material, printer, settings, (first.top_z_mm, first.height_mm))
    # the statistics, a layer at a time, from where the program's start left them
    moves_of = PathByPath(material, printer, program.em.volume, program.em.max_flow)
    o = oracle_of(program.w)
    p = material.printing
    travel_mm = 0.0
    done: list[tuple[PathByPath, float]] = []  # the statistics of the layers before a restart
    for i, lp in enumerate([*layers, None]):
        if i == restart_at:
            done.append((moves_of, travel_mm))
            moves_of, travel_mm = PathByPath(material, printer, 0.0, 0.0), 0.0
            o.restart()
        if lp is None:  # after the last layer
            break
        z = lp.top_z_mm
        o.lines += [f";LAYER:{i}", f";Z:{z:.4f} HEIGHT:{lp.height_mm:.4f}"]
        o.g0_z(z, Z_SPEED_MM_S)
        if not lp.paths:
            continue
        speed = p.first_layer_speed_mm_s if i == 0 else p.print_speed_mm_s
        moves = moves_of.layer(lp.paths, lp.height_mm, speed)
        role = ""
        for k, (path, route, hop) in enumerate(zip(lp.paths, lp.travels, lp.hops, strict=True)):
            pts = route.tolist()
            length = sum(math.dist(a, b) for a, b in pairwise(pts))
            travel_mm += length
            if length >= 1e-6:
                pull = p.retract_length_mm > 0 and length >= RETRACT_MIN_MM
                lift = hop and settings.z_hop_mm > 0
                if pull:
                    o.e_only(-p.retract_length_mm, p.retract_speed_mm_s)
                if lift:
                    o.g0_z(min(z + settings.z_hop_mm, printer.build_z_mm), Z_SPEED_MM_S)
                for x, y in pts[1:]:
                    o.g0(x, y, p.travel_speed_mm_s)
                if lift:
                    o.g0_z(z, Z_SPEED_MM_S)
                if pull:
                    o.e_only(p.retract_length_mm, p.retract_speed_mm_s)
            if path.role != role:
                role = path.role
                o.lines.append(f";TYPE:{role}")
            xy, e_mm, speeds = moves[k]
            for (x, y), e, v in zip(xy.tolist(), e_mm.tolist(), speeds.tolist(), strict=True):
                o.g1(x, y, e, v)
    o.lines.append(";TYPE:end")
    o.g0_z(min(layers[-1].top_z_mm + END_LIFT_MM, printer.build_z_mm), Z_SPEED_MM_S)
    parts = [*done, (moves_of, travel_mm)]
    volume, travel = 0.0, 0.0
    for part, part_travel in parts:  # added in file order
        volume, travel = volume + part.volume, travel + part_travel
    laid = {r: 0.0 for r in ROLES}
    for part, _ in parts:
        laid = {r: laid[r] + part.length_mm[r] for r in ROLES}
    flow = max(part.max_flow for part, _ in parts)
    stats = (volume - program.prime_volume, flow, laid, travel)
    return "\n".join(o.lines), o.filament, stats


def layers_part(text: str) -> str:
    """The lines from the first ``;LAYER:`` to the end's lift."""
    lines = text.splitlines()
    a = lines.index(";LAYER:0")
    b = lines.index(";TYPE:end")
    return "\n".join(lines[a : b + 2])


@settings(max_examples=60, deadline=None)
@given(
    st.data(),
    st.booleans(),
    st.sampled_from([0.0, 0.8]),
    st.sampled_from([0.0, 0.4]),
    st.booleans(),
    st.sampled_from([1, 7, BATCH_MOVES]),
)
def test_layers_written_in_bulk_are_the_layers_written_line_by_line(
    data: st.DataObject,
    relative_e: bool,
    retract_mm: float,
    z_hop_mm: float,
    travel_as_print: bool,
    batch: int,
) -> None:
    """ProgramWriter (layers in batches, travels and moves formatted at once) against the
    oracle, on random layers: travels of no length, short ones, routes of several legs,
    lifted ones, retractions, a layer with no path, a travel speed equal to the print speed
    (then no travel writes F after the first), batches of a few moves or of everything, and
    the last layers written on their own and followed (none of them, too)."""
    from ipmcfab.slicer import program

    material = load_material("xr-resin")
    p = material.printing
    update = {"retract_length_mm": retract_mm, "retract_speed_mm_s": 20.0}
    if travel_as_print:
        update["travel_speed_mm_s"] = p.print_speed_mm_s
    material = material.model_copy(update={"printing": p.model_copy(update=update)})
    printer = load_printer("ipmc-printer")
    chosen = SliceSettings(layer_height_mm=0.2, relative_e=relative_e, z_hop_mm=z_hop_mm)
    layers: list[LayerPaths] = []
    at = tuple(prime_line_mm(chosen)[-1].tolist())  # where the prime line leaves the nozzle
    for i in range(data.draw(st.integers(1, 4))):
        z = 0.2 * (i + 1)
        if i and data.draw(st.booleans()):
            layers.append(LayerPaths(i, z, 0.2, (), (), ()))  # nothing to print
            continue
        lp = synthetic_layer(i, z, data, at)
        layers.append(lp)
        at = (float(lp.paths[-1].end[0]), float(lp.paths[-1].end[1]))
    # the layers from ``restart`` on written on their own, as a forked child writes them
    restart = data.draw(st.none() | st.integers(1, len(layers)))
    expected, filament, stats = write_by_oracle(layers, material, printer, chosen, restart)
    saved = program.BATCH_MOVES
    program.BATCH_MOVES = batch
    try:
        pw = program.ProgramWriter("o", material, printer, chosen, (0.2, 0.2))
        for lp in layers[:restart]:
            pw.layer(lp)
        if restart is not None:
            pw.follow(program.write_layers(layers[restart:], material, printer, chosen))
        out = pw.finish()
    finally:
        program.BATCH_MOVES = saved
    assert layers_part(out.gcode) == expected
    assert out.filament_mm == filament
    # reckoned in batches of layers, the same sums as a layer at a time
    assert (out.part_volume_mm3, out.max_flow_mm3_s, out.length_mm, out.travel_mm) == stats


@pytest.mark.parametrize(
    ("retract_mm", "relative_e", "z_hop_mm", "travel_as_print"),
    [
        (0.0, True, 0.0, False),
        (0.8, True, 0.0, False),
        (0.8, False, 0.4, False),
        (0.0, False, 0.4, False),
        (0.0, True, 0.0, True),
    ],
)
def test_a_sliced_part_is_written_as_the_oracle_writes_it(
    retract_mm: float, relative_e: bool, z_hop_mm: float, travel_as_print: bool
) -> None:
    """A sliced part with holes (travel routed around them: routes of several legs) and
    islands (long travels that retract, and lifted ones) against the oracle; and with the
    travel as fast as the print, where a travel after a move at the print speed has no F."""
    from ipmcfab.slicer import slice_part

    material = load_material("xr-resin")
    update = {"retract_length_mm": retract_mm, "retract_speed_mm_s": 20.0}
    if travel_as_print:
        update["travel_speed_mm_s"] = material.printing.print_speed_mm_s
    printing = material.printing.model_copy(update=update)
    material = material.model_copy(update={"printing": printing})
    printer = load_printer("ipmc-printer")
    chosen = SliceSettings(layer_height_mm=0.2, relative_e=relative_e, z_hop_mm=z_hop_mm)
    plate = trimesh.creation.box([24.0, 10.0, 1.0])
    posts = [trimesh.creation.cylinder(radius=1.2, height=1.0) for _ in range(3)]
    for x, post in zip((-9.0, 0.0, 9.0), posts, strict=True):
        post.apply_translation([x, 0.0, 1.0])
    holes = [trimesh.creation.cylinder(radius=0.8, height=2.0) for _ in range(2)]
    for x, hole in zip((-4.5, 4.5), holes, strict=True):
        hole.apply_translation([x, 0.0, 0.0])
    part = trimesh.boolean.difference(
        [trimesh.boolean.union([plate, *posts], engine="manifold"), *holes], engine="manifold"
    )
    result = slice_part(part, material, printer, chosen)
    expected, filament, _ = write_by_oracle(list(result.layers), material, printer, chosen)
    assert layers_part(result.gcode) == expected
    assert result.filament_mm == filament
    # the cases asked for are exercised: E-only moves (retractions), more Z moves than
    # layers (lifts), routes of several legs
    lines = expected.splitlines()
    assert any(line.startswith("G1 E") for line in lines) == (retract_mm > 0)
    z_moves = sum(line.startswith("G0 Z") for line in lines)
    assert (z_moves > len(result.layers) + 1) == (z_hop_mm > 0)
    assert any(len(t) > 2 for lp in result.layers for t in lp.travels)
    bare = [b for a, b in pairwise(lines) if a.startswith("G1 X") and b.startswith("G0 X")]
    assert any(" F" not in line for line in bare) == travel_as_print


@pytest.mark.parametrize("relative_e", [True, False])
def test_a_part_planned_in_halves_is_written_as_the_oracle_writes_it(
    relative_e: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A sphere big enough to be planned in two halves: its second half is written on its own
    (in the forked child, where there is one) and put after the first, which is the oracle's
    file restarted at the split layer, statistics and all."""
    from ipmcfab.slicer import pipeline, slice_part
    from ipmcfab.slicer.halves import split_layer

    splits: list[int | None] = []

    def recorded(regions: list, width_mm: float) -> int | None:  # type: ignore[type-arg]
        splits.append(split_layer(regions, width_mm))
        return splits[-1]

    monkeypatch.setattr(pipeline, "split_layer", recorded)
    material, printer = load_material("xr-resin"), load_printer("ipmc-printer")
    chosen = SliceSettings(layer_height_mm=0.2, relative_e=relative_e)
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=8.0)
    result = slice_part(sphere, material, printer, chosen)
    assert len(splits) == 1 and splits[0] is not None
    layers = list(result.layers)
    expected, filament, stats = write_by_oracle(layers, material, printer, chosen, splits[0])
    assert layers_part(result.gcode) == expected
    assert result.filament_mm == filament
    s = result.stats
    assert (result.extruded_volume_mm3, s.max_flow_mm3_s, s.length_mm, s.travel_mm) == stats
