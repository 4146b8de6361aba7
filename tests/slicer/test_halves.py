"""A big part's second half of layers, planned, ordered and written in a forked child, changes
nothing."""

from __future__ import annotations

import os

import numpy as np
import pytest
import trimesh

from ipmcfab.slicer import SliceSettings, halves, pipeline, slice_part
from ipmcfab.slicer.halves import (
    FIRST_HALF_SHARE,
    LAYER_WORK_MM,
    SPLIT_MIN_BEAD_MM,
    Forked,
    JoinedLayers,
    can_fork,
    pack_layers,
    split_layer,
    unpack_layers,
)
from ipmcfab.slicer.layers import slice_layers
from ipmcfab.slicer.meshes import SolidMesh
from ipmcfab.slicer.paths import ExtrusionPath, LayerPaths
from ipmcfab.slicer.regions import layer_regions
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

needs_fork = pytest.mark.skipif(not can_fork(), reason="no fork on this platform")


@needs_fork
def test_the_child_computes_what_the_parent_would() -> None:
    parent = os.getpid()
    job = Forked(lambda: (os.getpid() != parent, np.arange(5) ** 2))
    in_child, squares = job.result()
    assert in_child and squares.tolist() == [0, 1, 4, 9, 16]


@needs_fork
def test_a_failing_child_leaves_the_work_to_the_parent() -> None:
    parent = os.getpid()

    def work() -> str:
        if os.getpid() != parent:
            raise MemoryError("only the child fails")
        return "done here"

    assert Forked(work).result() == "done here"
    with pytest.raises(ValueError, match="everywhere"):  # failing everywhere: the error
        Forked(lambda: int("everywhere")).result()


@needs_fork
def test_a_cancelled_child_is_gone() -> None:
    job = Forked(lambda: __import__("time").sleep(30))
    pid = job._pid
    assert pid is not None
    job.cancel()
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, 0)  # reaped already


def test_without_a_fork_the_work_is_done_on_asking(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(halves, "can_fork", lambda: False)
    calls: list[int] = []
    job = Forked(lambda: calls.append(1) or len(calls))
    assert calls == [] and job.result() == 1


def _layer(rng: np.random.Generator, index: int) -> LayerPaths:
    paths, travels = [], []
    for _ in range(int(rng.integers(0, 6))):
        k = int(rng.integers(2, 7))
        closed = bool(rng.random() < 0.4) and k >= 4
        pts = rng.uniform(0, 50, (k, 2))
        if closed:
            pts[-1] = pts[0]
        role = ("perimeter", "gap_fill", "solid_infill")[int(rng.integers(0, 3))]
        paths.append(ExtrusionPath(pts, rng.uniform(0.2, 0.6, k - 1), role, closed))  # type: ignore[arg-type]
        travels.append(rng.uniform(0, 50, (int(rng.integers(2, 5)), 2)))
    hops = tuple(bool(h) for h in rng.random(len(paths)) < 0.3)
    return LayerPaths(index, 0.1 * (index + 1), 0.1, tuple(paths), tuple(travels), hops)


def test_packed_layers_come_back_the_same_sharing_their_paths() -> None:
    rng = np.random.default_rng(7)
    layers = [_layer(rng, i) for i in range(12)]
    layers[5] = LayerPaths(5, 0.6, 0.1, layers[3].paths, layers[3].travels, layers[3].hops)
    back = unpack_layers(pack_layers(layers))
    assert len(back) == len(layers)
    for a, b in zip(layers, back, strict=True):
        assert (a.index, a.top_z_mm, a.height_mm, a.hops) == (
            b.index,
            b.top_z_mm,
            b.height_mm,
            b.hops,
        )
        assert len(a.paths) == len(b.paths) and len(a.travels) == len(b.travels)
        for p, q in zip(a.paths, b.paths, strict=True):
            assert p.points.tobytes() == q.points.tobytes()
            assert p.widths.tobytes() == q.widths.tobytes()
            assert (p.role, p.closed) == (q.role, q.closed)
        for s, t in zip(a.travels, b.travels, strict=True):
            assert s.tobytes() == t.tobytes()
    assert back[5].paths is back[3].paths  # a repeated layer's paths stay one object
    assert unpack_layers(pack_layers([])) == []


def _same_layers(a: LayerPaths, b: LayerPaths) -> bool:
    return (
        (a.index, a.top_z_mm, a.height_mm, a.hops) == (b.index, b.top_z_mm, b.height_mm, b.hops)
        and all(
            p.points.tobytes() == q.points.tobytes()
            and p.widths.tobytes() == q.widths.tobytes()
            and (p.role, p.closed) == (q.role, q.closed)
            for p, q in zip(a.paths, b.paths, strict=True)
        )
        and [t.tobytes() for t in a.travels] == [t.tobytes() for t in b.travels]
    )


def test_joined_layers_unpack_the_second_half_once_when_first_read() -> None:
    rng = np.random.default_rng(3)
    first = [_layer(rng, i) for i in range(4)]
    rest = [_layer(rng, i) for i in range(4, 9)]
    joined = JoinedLayers(first, pack_layers(rest))
    assert len(joined) == len(first) + len(rest)
    assert "_all" not in vars(joined)  # the length needs no unpacking
    last = joined[-1]
    assert joined[0] is first[0] and joined[len(joined) - 1] is last  # unpacked once, kept
    assert all(_same_layers(a, b) for a, b in zip(rest, joined[4:], strict=True))
    assert [lp.index for lp in joined] == [lp.index for lp in first + rest]
    # layers not packed (no child) join the same way
    assert all(_same_layers(a, b) for a, b in zip(JoinedLayers(first, rest), joined, strict=True))


MATERIAL, PRINTER = load_material("xr-resin"), load_printer("ipmc-printer")


def _regions(mesh: trimesh.Trimesh) -> list:  # type: ignore[type-arg]
    solid = SolidMesh.from_trimesh(mesh, "part").translated(-np.asarray(mesh.bounds)[0])
    return layer_regions(slice_layers(solid, 0.1, 0.1), 2, True)


def test_only_parts_whose_halves_plan_less_are_split() -> None:
    small = _regions(trimesh.creation.icosphere(subdivisions=3, radius=1.0))
    assert split_layer(small, 0.45) is None
    # a tall prism: much area, but each half would plan its one section again
    prism = _regions(trimesh.creation.box([40.0, 40.0, 10.0]))
    assert sum(r.area_mm2 for r in prism) / 0.45 > SPLIT_MIN_BEAD_MM
    assert split_layer(prism, 0.45) is None
    sphere = _regions(trimesh.creation.icosphere(subdivisions=4, radius=10.0))
    layer = split_layer(sphere, 0.45)
    assert layer is not None and 0 < layer < len(sphere)
    work = np.array([r.area_mm2 / 0.45 + LAYER_WORK_MM for r in sphere])
    # the first half holds its share of the work, to within one layer's
    assert abs(work[:layer].sum() - FIRST_HALF_SHARE * work.sum()) <= work.max()
    # a cone's layers cost alike whatever their area: it is split higher than its area's
    # share (which, with no work per layer, it would hold to within one layer's area)
    cone = _regions(trimesh.creation.cone(radius=15.0, height=20.0, sections=32))
    at = split_layer(cone, 0.45)
    area = np.array([r.area_mm2 for r in cone])
    assert at is not None and area[:at].sum() > FIRST_HALF_SHARE * area.sum() + area.max()


def test_the_gcode_is_the_same_with_or_without_the_child(monkeypatch: pytest.MonkeyPatch) -> None:
    children: list[bool] = []

    class Counted(Forked):  # type: ignore[type-arg]
        def result(self):  # type: ignore[no-untyped-def]
            children.append(self._pid is not None)
            return super().result()

    monkeypatch.setattr(pipeline, "Forked", Counted)
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    settings = SliceSettings(layer_height_mm=0.1)
    alone = slice_part(sphere, MATERIAL, PRINTER, settings, threads=1)
    assert children == []  # one thread: the second half in this process
    both = slice_part(sphere, MATERIAL, PRINTER, settings, threads=2)
    assert children == [can_fork()]  # a child planned and ordered it, where one can be forked
    assert alone.gcode == both.gcode
    assert len(alone.layers) == len(both.layers)
    assert all(_same_layers(a, b) for a, b in zip(alone.layers, both.layers, strict=True))
    # the second half written once, on its own, and put after the first
    assert both.gcode.count("G92 E0 ; E restarts") == 1
    assert alone.stats == both.stats and alone.filament_mm == both.filament_mm
