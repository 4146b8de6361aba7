"""The forked planner: a child's items are the ones this process would make, whatever it does."""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator

import pytest
import trimesh

from ipmcfab.errors import PrintabilityError
from ipmcfab.slicer import SliceSettings, slice_part
from ipmcfab.slicer.forks import fork_is_safe, forked_stream
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

PARENT = os.getpid()

needs_fork = pytest.mark.skipif(not fork_is_safe(), reason="no safe fork here (not Linux, 1 CPU)")


def squares(n: int, die_after: int | None = None, raise_at: int | None = None) -> Iterator[object]:
    """0, 1, 4, ... and, as the last item, the pid of the process that made them. In a child,
    exits abruptly after ``die_after`` items or raises at item ``raise_at``."""
    for i in range(n):
        child = os.getpid() != PARENT
        if child and die_after is not None and i == die_after:
            os._exit(3)
        if raise_at is not None and i == raise_at:
            raise ValueError(f"item {i}")
        yield i * i
    yield os.getpid()


def no_children_left() -> bool:
    try:
        os.waitpid(-1, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


@needs_fork
def test_a_child_makes_the_items_and_is_reaped() -> None:
    with forked_stream(lambda: squares(50)) as items:
        got = list(items)
    assert got[:-1] == [i * i for i in range(50)]
    assert got[-1] != PARENT  # made in a child
    assert no_children_left()


def test_without_fork_the_items_are_made_here() -> None:
    with forked_stream(lambda: squares(5), fork=False) as items:
        got = list(items)
    assert got == [0, 1, 4, 9, 16, PARENT]


@needs_fork
def test_a_child_that_dies_is_replaced_here() -> None:
    with forked_stream(lambda: squares(20, die_after=7)) as items:
        got = list(items)
    assert got[:-1] == [i * i for i in range(20)]
    assert got[-1] == PARENT  # the rest was made here, after the child's first 7
    assert no_children_left()


@needs_fork
def test_an_error_in_the_child_surfaces_here() -> None:
    with (
        pytest.raises(ValueError, match="item 4"),
        forked_stream(lambda: squares(10, raise_at=4)) as items,
    ):
        list(items)
    assert no_children_left()


@needs_fork
def test_leaving_early_stops_the_child() -> None:
    with forked_stream(lambda: squares(10**9)) as items:
        assert next(items) == 0
    assert no_children_left()


def test_no_fork_while_another_python_thread_runs() -> None:
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        assert not fork_is_safe()
        with forked_stream(lambda: squares(3)) as items:
            assert list(items)[-1] == PARENT
    finally:
        stop.set()
        worker.join()


MATERIAL, PRINTER = load_material("xr-resin"), load_printer("ipmc-printer")


@needs_fork
@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.icosphere(subdivisions=3, radius=6.0),
        trimesh.creation.annulus(r_min=0.5, r_max=3.0, height=2.0, sections=64),
    ],
    ids=["sphere", "tube"],
)
def test_forked_planning_writes_the_same_gcode(mesh: trimesh.Trimesh) -> None:
    settings = SliceSettings(layer_height_mm=0.1)
    alone = slice_part(mesh, MATERIAL, PRINTER, settings, fork=False)
    forked = slice_part(mesh, MATERIAL, PRINTER, settings, fork=True)
    assert forked.gcode == alone.gcode
    assert forked.stats == alone.stats
    assert no_children_left()


@needs_fork
def test_forked_planning_refuses_as_alone() -> None:
    # a 3 mm tall fin 0.1 mm thick: under the minimum bead, refused with --strict
    fin = trimesh.creation.box([10.0, 0.1, 3.0])
    base = trimesh.creation.box([10.0, 4.0, 1.0])
    base.apply_translation([0, 2.05, -1.0])
    part = trimesh.boolean.union([fin, base], engine="manifold")
    messages = []
    for fork in (False, True):
        with pytest.raises(PrintabilityError) as err:
            slice_part(part, MATERIAL, PRINTER, SliceSettings(), strict=True, fork=fork)
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert no_children_left()
