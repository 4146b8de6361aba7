"""A big part's layers in two halves, the second planned, ordered and written in a forked
process.

Planning and ordering are Python bound, so threads cannot share them out; a forked child can,
and it sees the parent's regions without copying them. What comes back is the second half's
G-code (:func:`~ipmcfab.slicer.program.write_layers`, which starts with ``G92 E0`` and
depends on nothing before it) and its ordered paths packed into a few flat arrays
(:func:`pack_layers`, not a pickle per path), unpacked only if someone reads them
(:class:`JoinedLayers`).

The G-code must not depend on whether the child ran: the second half's first layer is
ordered from the start position (where the first layer is entered too), not from wherever
the first half ended, and it is written as lines of its own, in every case
(:func:`split_layer` says where, from the part alone).
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from functools import cached_property
from typing import Any, Generic, TypeVar, overload

import numpy as np
import shapely
from numpy.typing import NDArray

from ipmcfab.slicer.paths import ROLES, ExtrusionPath, LayerPaths
from ipmcfab.slicer.regions import LayerRegions

__all__ = [
    "Forked",
    "can_fork",
    "split_layer",
    "pack_layers",
    "unpack_layers",
    "JoinedLayers",
    "Packed",
    "SPLIT_MIN_BEAD_MM",
    "FIRST_HALF_SHARE",
    "LAYER_WORK_MM",
]

T = TypeVar("T")

#: Least bead length (mm) that splitting takes off the busier process's planning (see
#: :func:`split_layer`). measured on this 2-core machine, slice_part with and without halves
#: (medians of 5-7): the fork costs 10-20 ms, lost on the benchmark's 30-layer thin parts and
#: the ribbed plate (prisms: nothing taken off); spheres of 2, 3, 5 and 7 mm radius (0.34 m
#: and more taken off) gain 23, 20, 28 and 64 ms. assumption: 0.25 m.
SPLIT_MIN_BEAD_MM = 250.0


#: Planning and ordering a layer costs about as much as this much bead (mm) on top of its
#: own bead (area over width): the work per layer that does not grow with its area. measured,
#: slice_part on a coarse 30 mm cone (every layer distinct, half its area in the lowest fifth
#: of its layers), medians of 3: 0.253 s with 0, 0.209 s with 1000, 0.198 s with 3000, 0.212 s
#: with 10000; the 20 mm sphere, an 8/3 mm torus and featuretype.STL the same with 0 and 1000
#: within this machine's noise. assumption: 1000 mm, the smallest value that helps the cone.
LAYER_WORK_MM = 1000.0


#: Share of the work (bead, and :data:`LAYER_WORK_MM` a layer) in the first half, which this
#: process plans, orders and writes while the child does the same with the rest (and then
#: packs its paths and hands them back). measured, featuretype.STL at 0.1 mm, slice_part in 5
#: fresh processes each, medians: 0.42 -> 2.33 s, 0.46 -> 2.07 s, 0.50 -> 2.14 s (with no
#: work per layer; with 1000 mm, 2.04 s against 2.04 s). assumption: what balances that part
#: balances others.
FIRST_HALF_SHARE = 0.46


def split_layer(regions: Sequence[LayerRegions], width_mm: float) -> int | None:
    """The first layer of the second half, or None when splitting would not pay.

    The first half holds :data:`FIRST_HALF_SHARE` of the work, every layer counted: its bead
    (area over ``width_mm``) and :data:`LAYER_WORK_MM`. Ordering takes time in proportion to
    the bead, repeated or not (measured on featuretype.STL, whose halves by distinct area took
    0.86 and 1.60 s, in the ratio of their whole areas), and each layer costs some besides.
    Planning is done once per distinct section (a layer whose islands repeat an earlier
    layer's exactly is planned with it), and each half plans its own: the split pays when the
    bead (area over ``width_mm``) of the distinct sections, less that of the busier half's,
    is at least :data:`SPLIT_MIN_BEAD_MM`. A prism's halves hold the same sections: none.
    """
    if len(regions) < 2:
        return None
    area = np.array([reg.area_mm2 for reg in regions])
    if area.sum() / width_mm < SPLIT_MIN_BEAD_MM:  # nothing to save: no need to compare sections
        return None
    work = area / width_mm + LAYER_WORK_MM
    layer = int(np.searchsorted(np.cumsum(work), FIRST_HALF_SHARE * work.sum())) + 1
    layer = min(max(layer, 1), len(regions) - 1)
    keys = [b"".join(shapely.to_wkb(np.array(r.islands, dtype=object)).tolist()) for r in regions]

    def distinct(lo: int, hi: int) -> float:
        return sum(dict(zip(keys[lo:hi], area[lo:hi].tolist(), strict=True)).values())

    n = len(regions)
    whole, first, second = distinct(0, n), distinct(0, layer), distinct(layer, n)
    saved = whole - max(first, second)
    return layer if saved / width_mm >= SPLIT_MIN_BEAD_MM else None


def pack_layers(layers: Sequence[LayerPaths]) -> Packed:
    """``layers`` as flat arrays; layers that share their paths (a repeated layer) share them
    in the arrays too."""
    slot_of: dict[int, int] = {}
    slots: list[LayerPaths] = []
    for lp in layers:
        if id(lp.paths) not in slot_of:
            slot_of[id(lp.paths)] = len(slots)
            slots.append(lp)
    paths = [p for lp in slots for p in lp.paths]
    travels = [t for lp in slots for t in lp.travels]
    role_index = {r: i for i, r in enumerate(ROLES)}
    return {
        "index": np.array([lp.index for lp in layers], dtype=np.int64),
        "top": np.array([lp.top_z_mm for lp in layers], dtype=float),
        "height": np.array([lp.height_mm for lp in layers], dtype=float),
        "slot": np.array([slot_of[id(lp.paths)] for lp in layers], dtype=np.int64),
        "paths_per_slot": np.array([len(lp.paths) for lp in slots], dtype=np.int64),
        "points": _stacked([p.points for p in paths]),
        "point_counts": np.array([len(p.points) for p in paths], dtype=np.int64),
        "widths": np.concatenate([p.widths for p in paths]) if paths else np.empty(0),
        "roles": np.array([role_index[p.role] for p in paths], dtype=np.int8),
        "closed": np.array([p.closed for p in paths], dtype=bool),
        "travel": _stacked(travels),
        "travel_counts": np.array([len(t) for t in travels], dtype=np.int64),
        "hops": np.array([h for lp in slots for h in lp.hops], dtype=bool),
    }


def _stacked(arrays: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    return np.concatenate(arrays) if arrays else np.empty((0, 2))


def unpack_layers(packed: Packed) -> list[LayerPaths]:
    """The layers :func:`pack_layers` packed (a repeated layer's paths shared again)."""
    counts = packed["point_counts"]
    ends = np.cumsum(counts).tolist()
    starts = [0, *ends[:-1]][: len(ends)]
    points, widths = packed["points"], packed["widths"]
    moves = np.cumsum(packed["travel_counts"]).tolist()
    travel_all = packed["travel"]
    travel = [travel_all[a:b] for a, b in zip([0, *moves[:-1]][: len(moves)], moves, strict=True)]
    roles, closed, hops = (
        packed["roles"].tolist(),
        packed["closed"].tolist(),
        packed["hops"].tolist(),
    )
    # a path of k points has k - 1 widths: path i's start in ``widths`` is its start less i
    paths = [
        ExtrusionPath.from_valid(points[a:b], widths[a - i : b - i - 1], ROLES[r], c)
        for i, (a, b, r, c) in enumerate(zip(starts, ends, roles, closed, strict=True))
    ]
    slots = []
    at = 0
    for n in packed["paths_per_slot"].tolist():
        slots.append(
            (tuple(paths[at : at + n]), tuple(travel[at : at + n]), tuple(hops[at : at + n]))
        )
        at += n
    return [
        LayerPaths(index, top, height, *slots[slot])
        for index, top, height, slot in zip(
            packed["index"].tolist(),
            packed["top"].tolist(),
            packed["height"].tolist(),
            packed["slot"].tolist(),
            strict=True,
        )
    ]


#: A run of layers as :func:`pack_layers` packs them.
Packed = dict[str, NDArray[Any]]


class JoinedLayers(Sequence[LayerPaths]):
    """``first``, then ``rest``: layers, or layers :func:`pack_layers` packed, which are
    unpacked when first read (the G-code is written by then: the paths are needed only by who
    asks for them, a preview)."""

    def __init__(self, first: Sequence[LayerPaths], rest: Sequence[LayerPaths] | Packed) -> None:
        self._first, self._rest = tuple(first), rest

    @cached_property
    def _all(self) -> tuple[LayerPaths, ...]:
        rest = self._rest
        return self._first + tuple(unpack_layers(rest) if isinstance(rest, dict) else rest)

    def __len__(self) -> int:
        rest = self._rest
        return len(self._first) + len(rest["index"] if isinstance(rest, dict) else rest)

    @overload
    def __getitem__(self, i: int) -> LayerPaths: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[LayerPaths, ...]: ...
    def __getitem__(self, i: int | slice) -> LayerPaths | tuple[LayerPaths, ...]:
        return self._all[i]

    def __iter__(self) -> Iterator[LayerPaths]:
        return iter(self._all)


def can_fork() -> bool:
    """Whether :class:`Forked` runs its work in a child: on Linux (fork is unsafe on macOS and
    absent on Windows)."""
    return sys.platform.startswith("linux") and hasattr(os, "fork")


class Forked(Generic[T]):
    """``work()`` computed in a forked child while the caller goes on; :meth:`result` waits.

    The child hands its result back through an unnamed temporary file (a pipe would stall it
    until the parent reads). When no child can be forked, or the child fails in any way, the
    work is done in this process when the result is asked for: the result is the same, and
    so is any error it raises.
    """

    def __init__(self, work: Callable[[], T]) -> None:
        self._work = work
        self._pid: int | None = None
        if not can_fork():
            return
        self._file = tempfile.TemporaryFile()
        pid = os.fork()
        if pid == 0:  # the child: compute, hand over, leave without running exit handlers
            status = 1
            try:
                pickle.dump(work(), self._file, protocol=pickle.HIGHEST_PROTOCOL)
                self._file.flush()
                status = 0
            finally:
                os._exit(status)
        self._pid = pid

    def result(self) -> T:
        """The work's result (raising what the work raises)."""
        if self._pid is not None:
            pid, self._pid = self._pid, None
            _, status = os.waitpid(pid, 0)
            with self._file:
                if os.waitstatus_to_exitcode(status) == 0:
                    self._file.seek(0)
                    try:
                        return pickle.load(self._file)
                    except Exception:  # noqa: BLE001 - a broken hand-over: do the work here
                        pass
        return self._work()

    def cancel(self) -> None:
        """Stop the child, if one is still running (the caller failed and will not ask)."""
        if self._pid is not None:
            pid, self._pid = self._pid, None
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            self._file.close()
