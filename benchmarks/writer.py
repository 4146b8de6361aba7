"""Writing a layer's G-code: the bulk writer against the travel-by-travel one it replaced.

``ProgramWriter.layer`` (the moves of a layer, the travel to each path and the lines) is timed
on layers already sliced and ordered, for: trimesh's featuretype.STL scaled to mm
(``/work/wt/featuretype-in.stl`` or ``--featuretype PATH``; skipped with a message when it is
not there), the 20 mm sphere of benchmarks/slicer.py, and a plate of our own with holes and
posts, printed with retraction and z-hop (so routes around holes, lifted travels and
retractions all occur). The baseline is a copy, kept below, of the writer as it was: each
path's travel written by a callback (route length, retraction, lift, one ``G0`` per leg,
``;TYPE:``) between the G1 lines of the layer formatted at once. Both run in this process,
alternately, ``--runs`` times; medians and their ratio are printed, and both programs must be
the same text with the same statistics (filament, part volume, highest flow, length per role,
travel), or the script fails.

Run: ``.venv/bin/python benchmarks/writer.py [--runs 9]``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from itertools import pairwise
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slicer as bench  # noqa: E402  (benchmarks/slicer.py: its parts and settings)

from ipmcfab.slicer import SliceSettings, slice_part  # noqa: E402
from ipmcfab.slicer.feeds import limited_speed_mm_s  # noqa: E402
from ipmcfab.slicer.flow import bead_area_mm2  # noqa: E402
from ipmcfab.slicer.paths import ROLES, ExtrusionPath, LayerPaths  # noqa: E402
from ipmcfab.slicer.pipeline import place_on_bed  # noqa: E402
from ipmcfab.slicer.program import (  # noqa: E402
    RETRACT_MIN_MM,
    ROLE_INDEX,
    Z_SPEED_MM_S,
    LayerMoves,
    ProgramWriter,
    _Emitter,
)
from ipmcfab.slicer.writer import GcodeWriter, round_half_even  # noqa: E402
from ipmcfab.specs.materials import Material  # noqa: E402

FEATURETYPE = Path("/work/wt/featuretype-in.stl")


# --- the baseline: the writer before the bulk travels, copied as it was -------------------
def _old_extrude_paths(
    w: GcodeWriter,
    xy: NDArray[np.float64],
    e_mm: NDArray[np.float64],
    speeds_mm_s: NDArray[np.float64],
    starts: Sequence[int],
    between: Callable[[int], None],
) -> None:
    n = len(e_mm)
    if n == 0:
        return
    target = np.cumsum(np.concatenate(([w._target_e], e_mm)))[1:]
    total = round_half_even(target, 5)
    if w._relative:
        value = round_half_even(total - np.concatenate(([w._written_e], total[:-1])), 5)
    else:
        value = total.copy()
    value[value == 0] = 0.0
    feed = round_half_even(np.asarray(speeds_mm_s, dtype=float) * 60.0, 3)
    lines = [
        f"G1 X{x:.3f} Y{y:.3f} E{e:.5f}"
        for x, y, e in zip(xy[:, 0].tolist(), xy[:, 1].tolist(), value.tolist(), strict=True)
    ]
    feeds = feed.tolist()
    first = np.zeros(n, dtype=bool)
    first[list(starts)] = True
    for i in np.flatnonzero(~first[1:] & (feed[1:] != feed[:-1])).tolist():
        lines[i + 1] += f" F{feeds[i + 1]:.3f}"
    ends = [*starts[1:], n]
    out = w._lines
    for k, (a, b) in enumerate(zip(starts, ends, strict=True)):
        if k:
            between(k)
        if feeds[a] != w._feed:
            lines[a] += f" F{feeds[a]:.3f}"
        out.extend(lines[a:b])
        w._feed = feeds[b - 1]
    w._target_e, w._written_e = float(target[-1]), float(total[-1])


def _old_e_only(w: GcodeWriter, e_mm: float, speed_mm_s: float) -> None:
    w._target_e += e_mm
    total = round(w._target_e, 5)
    value = total - w._written_e if w._relative else total
    w._written_e = total
    w._lines.append(f"G1 E{value:.5f}{w._f(speed_mm_s)}")


def _old_route_mm(points: list[list[float]]) -> float:
    if len(points) == 2:
        return math.dist(points[0], points[1])
    return sum(math.dist(a, b) for a, b in pairwise(points))


def _old_retracts(em: _Emitter, travel_mm: float) -> bool:
    return em.p.retract_length_mm > 0 and travel_mm >= RETRACT_MIN_MM


def _old_travel(
    em: _Emitter, points: list[list[float]], hop: bool, z: float, hop_mm: float
) -> None:
    length = _old_route_mm(points)
    em.travel_mm += length
    if length < 1e-6:
        return
    retracted = False
    if _old_retracts(em, length):
        _old_e_only(em.w, -em.p.retract_length_mm, em.p.retract_speed_mm_s)
        retracted = True
    if hop and hop_mm > 0:
        em.w.move_z(min(z + hop_mm, em.z_max), Z_SPEED_MM_S)
    for x, y in points[1:]:
        em.w.travel(x, y, em.p.travel_speed_mm_s)
    if hop and hop_mm > 0:
        em.w.move_z(z, Z_SPEED_MM_S)
    if retracted:
        _old_e_only(em.w, em.p.retract_length_mm, em.p.retract_speed_mm_s)


def _old_write_layer_paths(
    em: _Emitter, lp: LayerPaths, moves: LayerMoves, z: float, hop_mm: float
) -> None:
    paths, hops = lp.paths, lp.hops
    points = [t.tolist() for t in lp.travels]
    current = ""

    def before(k: int) -> None:
        nonlocal current
        _old_travel(em, points[k], hops[k], z, hop_mm)
        name = paths[k].role
        if name != current:
            current = name
            em.w.comment(f"TYPE:{name}")

    cuts = [k for k in range(1, len(paths)) if _old_retracts(em, _old_route_mm(points[k]))]
    starts = moves.starts.tolist()
    for first, stop in pairwise([0, *cuts, len(paths)]):
        before(first)
        a, b = starts[first], moves.of_path(stop - 1).stop

        def between(j: int, first: int = first) -> None:
            before(first + j)

        _old_extrude_paths(
            em.w,
            moves.xy[a:b],
            moves.e_mm[a:b],
            moves.speed_mm_s[a:b],
            [s - a for s in starts[first:stop]],
            between,
        )


def _old_moves(
    em: _Emitter, paths: Sequence[ExtrusionPath], height_mm: float, nominal_mm_s: float
) -> LayerMoves:
    widths = np.concatenate([p.widths for p in paths])
    points = np.concatenate([p.points for p in paths])
    counts = np.fromiter((len(p.points) for p in paths), dtype=np.int64, count=len(paths))
    firsts = np.cumsum(counts) - counts
    step = np.diff(points, axis=0)
    lengths = np.delete(np.hypot(step[:, 0], step[:, 1]), firsts[1:] - 1)
    area = bead_area_mm2(widths, height_mm)
    speed = limited_speed_mm_s(area, nominal_mm_s, em.p, em.fil_d)
    melt = lengths * area * em.p.extrusion_multiplier
    em.volume += float(melt.sum())
    em.max_flow = max(em.max_flow, float(np.max(area * speed * em.p.extrusion_multiplier)))
    starts = firsts - np.arange(len(paths))
    role = np.fromiter((ROLE_INDEX[p.role] for p in paths), dtype=np.int64, count=len(paths))
    laid = np.bincount(role, np.add.reduceat(lengths, starts), minlength=len(ROLES))
    for r, mm in zip(ROLES, laid.tolist(), strict=True):
        em.length_mm[r] += mm
    targets = np.delete(points, firsts, axis=0)
    return LayerMoves(targets, melt / em.fil_area, np.asarray(speed, dtype=float), starts, role)


def _old_layer(program: ProgramWriter, layer: LayerPaths) -> None:
    w, em, p = program.w, program.em, program.material.printing
    z = float(layer.top_z_mm)
    speed = p.first_layer_speed_mm_s if layer.index == 0 else p.print_speed_mm_s
    w.comment(f"LAYER:{layer.index}")
    w.comment(f"Z:{z:.4f} HEIGHT:{layer.height_mm:.4f}")
    w.move_z(z, Z_SPEED_MM_S)
    if layer.paths:
        moves = _old_moves(em, layer.paths, layer.height_mm, speed)
        _old_write_layer_paths(em, layer, moves, z, program.settings.z_hop_mm)
    program.layers += 1
    program.top_z_mm = z


# --- the parts -----------------------------------------------------------------------------
def plate_with_holes() -> trimesh.Trimesh:
    """A 24 x 10 x 1 mm plate with two holes and three posts: routes around the holes,
    lifted travels between the posts."""
    plate = trimesh.creation.box([24.0, 10.0, 1.0])
    posts = [trimesh.creation.cylinder(radius=1.2, height=4.0) for _ in range(3)]
    for x, post in zip((-9.0, 0.0, 9.0), posts, strict=True):
        post.apply_translation([x, 0.0, 2.0])
    holes = [trimesh.creation.cylinder(radius=0.8, height=2.0) for _ in range(2)]
    for x, hole in zip((-4.5, 4.5), holes, strict=True):
        hole.apply_translation([x, 0.0, 0.0])
    part = trimesh.boolean.difference(
        [trimesh.boolean.union([plate, *posts], engine="manifold"), *holes], engine="manifold"
    )
    return place_on_bed(part, bench.PRINTER)[0]


def retracting(material: Material) -> Material:
    printing = material.printing.model_copy(
        update={"retract_length_mm": 0.8, "retract_speed_mm_s": 20.0}
    )
    return material.model_copy(update={"printing": printing})


Case = tuple[str, trimesh.Trimesh, Material, SliceSettings]


def cases(featuretype: Path) -> list[Case]:
    out: list[Case] = []
    if featuretype.is_file():
        mesh = trimesh.load(featuretype)
        assert isinstance(mesh, trimesh.Trimesh)
        out.append(("featuretype", mesh, bench.MATERIAL, SliceSettings(layer_height_mm=0.1)))
    else:
        print(f"featuretype: skipped ({featuretype} not found; pass --featuretype PATH)")
    out.append(
        (
            "sphere-20",
            bench.parts()["sphere-20"],
            bench.MATERIAL,
            SliceSettings(layer_height_mm=0.1),
        )
    )
    out.append(
        (
            "plate, retract + hop",
            plate_with_holes(),
            retracting(bench.MATERIAL),
            SliceSettings(layer_height_mm=0.1, z_hop_mm=0.4),
        )
    )
    return out


def write(
    layers: Sequence[LayerPaths],
    material: Material,
    settings: SliceSettings,
    layer: Callable[[ProgramWriter, LayerPaths], None],
) -> tuple[float, str]:
    """Seconds to write the program of ``layers`` with ``layer`` (start, layers and end:
    the new writer writes its last batch of layers at the end), and the program's text with
    its statistics (filament, volume, flow, length per role, travel) after it."""
    first = (float(layers[0].top_z_mm), float(layers[0].height_mm))
    start = time.perf_counter()
    program = ProgramWriter("mesh", material, bench.PRINTER, settings, first)
    for lp in layers:
        layer(program, lp)
    out = program.finish()
    took = time.perf_counter() - start
    stats = (out.filament_mm, out.part_volume_mm3, out.max_flow_mm3_s, out.length_mm, out.travel_mm)
    return took, out.gcode + repr(stats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=9)
    parser.add_argument("--featuretype", type=Path, default=FEATURETYPE)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; medians of {args.runs} runs")
    print(f"{'part':22s} {'layers':>6s} {'paths':>7s} {'lines':>8s} {'old s':>7s} {'new s':>7s}"
          f" {'old/new':>7s}")  # fmt: skip
    for name, mesh, material, settings in cases(args.featuretype):
        layers = slice_part(mesh, material, bench.PRINTER, settings).layers
        old: list[float] = []
        new: list[float] = []
        for _ in range(args.runs):
            t_old, text_old = write(layers, material, settings, _old_layer)
            t_new, text_new = write(layers, material, settings, ProgramWriter.layer)
            if text_old != text_new:
                raise SystemExit(
                    f"{name}: the new writer's text or statistics differ from the old's"
                )
            old.append(t_old)
            new.append(t_new)
        a, b = statistics.median(old), statistics.median(new)
        paths = sum(len(lp.paths) for lp in layers)
        print(f"{name:22s} {len(layers):6d} {paths:7d} {text_new.count(chr(10)):8d} {a:7.3f}"
              f" {b:7.3f} {a / b:7.2f}")  # fmt: skip
    print("texts and statistics identical: yes")


if __name__ == "__main__":
    main()
