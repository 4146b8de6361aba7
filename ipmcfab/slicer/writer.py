"""The G-code writer: formats lines, nothing else.

Numbers have fixed precision: 3 decimals for X, Y, Z and F (mm, mm/min), 5 for E (mm). The
extruder position is advanced by the rounded step actually written, so the sum of the E
values in the file never drifts from the filament the program asked for.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["GcodeWriter"]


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
        self.extrude_lists(pts[:, 0].tolist(), pts[:, 1].tolist(), e.tolist(), speeds.tolist())

    def extrude_lists(
        self, xs: list[float], ys: list[float], e_mm: list[float], speeds_mm_s: list[float]
    ) -> None:
        """:meth:`extrude` for moves already as plain lists (the fast path for many short paths)."""
        lines = self._lines
        relative = self._relative
        target, written, feed = self._target_e, self._written_e, self._feed
        speed = None  # the last speed seen: a path's moves mostly share one
        for x, y, de, v in zip(xs, ys, e_mm, speeds_mm_s, strict=True):
            target += de
            total = round(target, 5)
            value = (round(total - written, 5) if relative else total) or 0.0  # never "-0.00000"
            written = total
            if v != speed:
                speed = v
                f = round(v * 60.0, 3)
                if f != feed:
                    feed = f
                    lines.append(f"G1 X{x:.3f} Y{y:.3f} E{value:.5f} F{f:.3f}")
                    continue
            lines.append(f"G1 X{x:.3f} Y{y:.3f} E{value:.5f}")
        self._target_e, self._written_e, self._feed = target, written, feed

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
