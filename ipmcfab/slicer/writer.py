"""The G-code writer: formats lines, nothing else.

Numbers have fixed precision: 3 decimals for X, Y, Z and F (mm, mm/min), 5 for E (mm). The
extruder position is advanced by the rounded step actually written, so the sum of the E
values in the file never drifts from the filament the program asked for.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GcodeWriter", "round_half_even"]


def _nothing_between(k: int) -> None:
    """A single path has nothing between its moves."""


def round_half_even(values: NDArray[np.float64], decimals: int) -> NDArray[np.float64]:
    """``[round(v, decimals) for v in values]``, exactly as Python rounds, for a whole array.

    Python rounds the exact binary value to the nearest decimal (half to even) and returns
    the double nearest that decimal; scaling, ``rint`` and dividing back does the same except
    where the scaled value's own rounding error may cross a half: those few are left to Python.
    """
    scale = 10.0**decimals
    scaled = values * scale
    out: NDArray[np.float64] = np.rint(scaled) / scale
    off_half = np.abs(scaled - np.floor(scaled) - 0.5)
    # 1e-12 relative: ten thousand times the 1.1e-16 relative error of the product
    for i in np.flatnonzero(off_half <= np.maximum(np.abs(scaled), 1.0) * 1e-12).tolist():
        out[i] = round(float(values[i]), decimals)
    return out


class GcodeWriter:
    """Accumulates G-code lines. Positions in mm, speeds in mm/s (written as F in mm/min).

    relative_e : M83 (each E is a step) when True, M82 (E is the running total) when False.
    """

    def __init__(self, relative_e: bool = True) -> None:
        self._lines: list[str] = []
        self._relative = relative_e
        self._target_e = 0.0
        self._written_e = 0.0
        self._feed: float | None = None
        self._z: float | None = None

    @property
    def filament_mm(self) -> float:
        """Filament pushed so far, as written in the file (mm)."""
        return self._written_e

    def text(self) -> str:
        """The program so far, one command per line, ending in a newline."""
        return "\n".join(self._lines) + "\n"

    def raw(self, command: str, comment: str = "") -> None:
        """Write ``command`` as is, with an optional trailing comment."""
        self._lines.append(f"{command} ; {comment}" if comment else command)

    def comment(self, text: str) -> None:
        """Write a comment line."""
        self._lines.append(f";{text}")

    def extrusion_mode(self) -> None:
        """Write M83 or M82 and reset E to zero."""
        self._lines.append("M83 ; relative E" if self._relative else "M82 ; absolute E")
        self.reset_e()

    def reset_e(self) -> None:
        """Write ``G92 E0``; the E total restarts at zero."""
        self._lines.append("G92 E0")
        self._target_e = self._written_e = 0.0

    def _f(self, speed_mm_s: float) -> str:
        feed = round(speed_mm_s * 60.0, 3)
        if feed == self._feed:
            return ""
        self._feed = feed
        return f" F{feed:.3f}"

    def travel(self, x: float, y: float, speed_mm_s: float) -> None:
        """Non-extruding XY move."""
        self._lines.append(f"G0 X{x:.3f} Y{y:.3f}{self._f(speed_mm_s)}")

    def move_z(self, z: float, speed_mm_s: float) -> None:
        """Non-extruding Z move (none is written when Z is already there)."""
        z = round(z, 3)
        if z == self._z:
            return
        self._z = z
        self._lines.append(f"G0 Z{z:.3f}{self._f(speed_mm_s)}")

    def extrude(self, xy: ArrayLike, e_mm: ArrayLike, speed_mm_s: ArrayLike) -> None:
        """Extruding moves to ``xy`` (n, 2), pushing ``e_mm`` (n,) at ``speed_mm_s`` (n,).

        The E written for move i is the rounded running total after move i minus the rounded
        total before it (M83), or the rounded running total itself (M82).
        """
        pts = np.asarray(xy, dtype=float).reshape(-1, 2)
        e = np.asarray(e_mm, dtype=float).reshape(-1)
        speeds = np.broadcast_to(np.asarray(speed_mm_s, dtype=float), (len(e),))
        self.extrude_paths(pts, e, speeds, [0], _nothing_between)

    def extrude_paths(
        self,
        xy: NDArray[np.float64],
        e_mm: NDArray[np.float64],
        speeds_mm_s: NDArray[np.float64],
        starts: Sequence[int],
        between: Callable[[int], None],
    ) -> None:
        """The extruding moves of consecutive paths, E and F as :meth:`extrude` describes.

        xy (n, 2), e_mm (n,), speeds_mm_s (n,) : every move's target (mm), filament (mm) and
        speed (mm/s), path ``k``'s from ``starts[k]`` on. ``between(k)`` writes what comes
        between path ``k - 1`` and path ``k`` (the travel), for ``k >= 1``, and must not move
        the extruder. E and F are
        computed for all the moves at once: the running total is a cumulative sum (the
        additions in file order) and the rounding is Python's (:func:`round_half_even`). F is
        written where it changes.
        """
        n = len(e_mm)
        if n == 0:
            return
        target = np.cumsum(np.concatenate(([self._target_e], e_mm)))[1:]
        total = round_half_even(target, 5)
        if self._relative:
            value = round_half_even(total - np.concatenate(([self._written_e], total[:-1])), 5)
        else:
            value = total.copy()
        value[value == 0] = 0.0  # never "-0.00000"
        feed = round_half_even(np.asarray(speeds_mm_s, dtype=float) * 60.0, 3)
        lines = [
            f"G1 X{x:.3f} Y{y:.3f} E{e:.5f}"
            for x, y, e in zip(xy[:, 0].tolist(), xy[:, 1].tolist(), value.tolist(), strict=True)
        ]
        feeds = feed.tolist()
        first = np.zeros(n, dtype=bool)
        first[list(starts)] = True
        # Within a path, F is written where it changes; at a path's start, against whatever
        # the travel before it left.
        for i in np.flatnonzero(~first[1:] & (feed[1:] != feed[:-1])).tolist():
            lines[i + 1] += f" F{feeds[i + 1]:.3f}"
        ends = [*starts[1:], n]
        out = self._lines
        for k, (a, b) in enumerate(zip(starts, ends, strict=True)):
            if k:
                between(k)
            if feeds[a] != self._feed:
                lines[a] += f" F{feeds[a]:.3f}"
            out.extend(lines[a:b])
            self._feed = feeds[b - 1]
        self._target_e, self._written_e = float(target[-1]), float(total[-1])

    def _e_only(self, e_mm: float, speed_mm_s: float) -> None:
        self._target_e += e_mm
        total = round(self._target_e, 5)
        value = total - self._written_e if self._relative else total
        self._written_e = total
        self._lines.append(f"G1 E{value:.5f}{self._f(speed_mm_s)}")

    def retract(self, length_mm: float, speed_mm_s: float) -> None:
        """Pull the filament back by ``length_mm`` (negative E, no motion)."""
        self._e_only(-length_mm, speed_mm_s)

    def unretract(self, length_mm: float, speed_mm_s: float) -> None:
        """Push the filament forward again by ``length_mm``."""
        self._e_only(length_mm, speed_mm_s)
