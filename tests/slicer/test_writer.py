"""The writer's exact output, and E that never drifts from the requested filament."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.slicer.writer import GcodeWriter


def test_relative_extrusion_lines_are_exact() -> None:
    w = GcodeWriter(relative_e=True)
    w.extrusion_mode()
    w.move_z(0.2, 5)
    w.move_z(0.2, 5)  # already there: nothing written
    w.travel(10, 20.5, 60)
    w.extrude([[11, 20.5], [12.25, 21]], [0.123456, 0.1], [10, 10])
    w.extrude([[13, 21]], [0.05], [8])
    w.retract(0.5, 20)
    assert w.text().splitlines() == [
        "M83 ; relative E",
        "G92 E0",
        "G0 Z0.200 F300.000",
        "G0 X10.000 Y20.500 F3600.000",
        "G1 X11.000 Y20.500 E0.12346 F600.000",
        "G1 X12.250 Y21.000 E0.10000",
        "G1 X13.000 Y21.000 E0.05000 F480.000",
        "G1 E-0.50000 F1200.000",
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


def extrude_one_by_one(
    w: GcodeWriter, xs: list[float], ys: list[float], es: list[float], vs: list[float]
) -> None:
    """The writer's E and F rule written out move by move in plain floats, as the writer did
    before it reckoned whole layers (the oracle of the array form): the running total in
    file order, each E the rounded total less the rounded total before it (M83) or the total
    (M82), F where it changes."""
    target, written, feed = w._target_e, w._written_e, w._feed
    for x, y, de, v in zip(xs, ys, es, vs, strict=True):
        target += de
        total = round(target, 5)
        value = (round(total - written, 5) if w._relative else total) or 0.0
        written = total
        f = round(v * 60.0, 3)
        line = f"G1 X{x:.3f} Y{y:.3f} E{value:.5f}"
        if f != feed:
            feed, line = f, f"{line} F{f:.3f}"
        w._lines.append(line)
    w._target_e, w._written_e, w._feed = target, written, feed


@given(
    st.lists(st.lists(MOVE, min_size=1, max_size=6), min_size=1, max_size=12),
    st.booleans(),
    st.floats(0, 500),
)
def test_paths_at_once_write_what_path_by_path_writes(
    paths: list[list[tuple[float, float, float, float]]], relative: bool, start_e: float
) -> None:
    """extrude_paths (a layer's moves reckoned at once) against the rule move by move, with a
    travel between paths, from an extruder that has already pushed ``start_e``."""
    one, many = GcodeWriter(relative_e=relative), GcodeWriter(relative_e=relative)
    extrude_one_by_one(one, [0.0], [0.0], [start_e], [10.0])
    many.extrude([[0, 0]], [start_e], [10])
    for k, path in enumerate(paths):
        if k:
            one.travel(k, k, 60.0)
        xs, ys, es, vs = (list(c) for c in zip(*path, strict=True))
        extrude_one_by_one(one, xs, ys, es, vs)
    moves = [m for path in paths for m in path]
    starts = np.cumsum([0] + [len(p) for p in paths[:-1]]).tolist()
    arr = np.array(moves, dtype=float).reshape(-1, 4)
    many.extrude_paths(arr[:, :2], arr[:, 2], arr[:, 3], starts, lambda k: many.travel(k, k, 60.0))
    assert many.text() == one.text()
    assert many.filament_mm == one.filament_mm
    # the state carries on alike
    extrude_one_by_one(one, [1.0], [1.0], [0.01], [10.0])
    many.extrude([[1, 1]], [0.01], [10])
    assert many.text() == one.text()


@pytest.mark.parametrize(
    ("retract_mm", "relative_e", "z_hop_mm"),
    [(0.0, True, 0.0), (0.8, True, 0.0), (0.8, False, 0.4), (0.0, False, 0.4)],
)
def test_a_layer_written_at_once_is_the_layer_written_path_by_path(
    retract_mm: float, relative_e: bool, z_hop_mm: float
) -> None:
    """ProgramWriter.layer (moves reckoned in blocks between retractions) against a loop that
    travels and extrudes one path at a time, on a part with holes and islands (so there are
    long travels that retract, and lifted ones)."""
    from ipmcfab.slicer import SliceSettings, slice_part
    from ipmcfab.slicer.program import Z_SPEED_MM_S, ProgramWriter
    from ipmcfab.specs.materials import load_material
    from ipmcfab.specs.printer import load_printer

    material = load_material("xr-resin")
    printing = material.printing.model_copy(
        update={"retract_length_mm": retract_mm, "retract_speed_mm_s": 20.0}
    )
    material = material.model_copy(update={"printing": printing})
    printer = load_printer("ipmc-printer")
    settings = SliceSettings(layer_height_mm=0.2, relative_e=relative_e, z_hop_mm=z_hop_mm)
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
    result = slice_part(part, material, printer, settings)
    first = (float(result.layers[0].top_z_mm), float(result.layers[0].height_mm))
    reference = ProgramWriter("mesh", material, printer, settings, first)
    p = material.printing
    for layer in result.layers:
        z = float(layer.top_z_mm)
        w, em = reference.w, reference.em
        w.comment(f"LAYER:{layer.index}")
        w.comment(f"Z:{z:.4f} HEIGHT:{layer.height_mm:.4f}")
        w.move_z(z, Z_SPEED_MM_S)
        speed = p.first_layer_speed_mm_s if layer.index == 0 else p.print_speed_mm_s
        role = ""
        moves = em.moves(layer.paths, layer.height_mm, speed)
        for k, (path, route, hop) in enumerate(
            zip(layer.paths, layer.travels, layer.hops, strict=True)
        ):
            em.travel(route.tolist(), hop, z, settings.z_hop_mm)
            if path.role != role:
                role = path.role
                w.comment(f"TYPE:{role}")
            mine = moves.of_path(k)
            w.extrude(moves.xy[mine], moves.e_mm[mine], moves.speed_mm_s[mine])
        reference.layers += 1
        reference.top_z_mm = z
    expected = reference.finish(result.left_out).gcode
    assert result.gcode == expected
    # the cases asked for are exercised: E-only moves (retractions), more Z moves than layers
    lines = expected.splitlines()
    assert any(line.startswith("G1 E") for line in lines) == (retract_mm > 0)
    z_moves = sum(line.startswith("G0 Z") for line in lines)
    assert (z_moves > len(result.layers) + 1) == (z_hop_mm > 0)
