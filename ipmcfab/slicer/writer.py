"""The G-code writer: formats lines, nothing else.

Numbers have fixed precision: 3 decimals for X, Y, Z and F (mm, mm/min), 5 for E (mm). The
extruder position is advanced by the rounded step actually written, so the sum of the E
values in the file never drifts from the filament the program asked for.

A layer's lines are formatted at once (:meth:`GcodeWriter.extrude_paths`): every number is
rounded as Python rounds it, spelled out of digit tables into a byte matrix, one row a line,
and the NUL bytes that pad the matrix are dropped, which leaves the text ``%.3f``/``%.5f``
would write line by line.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GcodeWriter", "Route", "Travels", "round_half_even"]


def _rounded_scaled(values: NDArray[np.float64], decimals: int) -> NDArray[np.float64]:
    """``values * 10**decimals`` rounded to whole numbers as ``round(v, decimals)`` rounds.

    Python rounds the exact binary value to the nearest decimal (half to even); scaling and
    ``rint`` does the same except where the scaled value's own rounding error may cross a
    half: those few are left to Python.
    """
    scale = 10.0**decimals
    scaled = values * scale
    out: NDArray[np.float64] = np.rint(scaled)
    off_half = np.abs(scaled - np.floor(scaled) - 0.5)
    # 1e-12 relative: ten thousand times the 1.1e-16 relative error of the product
    for i in np.flatnonzero(off_half <= np.maximum(np.abs(scaled), 1.0) * 1e-12).tolist():
        out[i] = round(round(float(values[i]), decimals) * scale)
    return out


def round_half_even(values: NDArray[np.float64], decimals: int) -> NDArray[np.float64]:
    """``[round(v, decimals) for v in values]``, exactly as Python rounds, for a whole array."""
    # n / 10**d is the double nearest the decimal, which is what round returns
    return _rounded_scaled(values, decimals) / 10.0**decimals


# The text of a line is built of 4-byte words (uint32), each holding up to four characters
# right-aligned after NUL padding; the NULs are dropped at the end.
def _words(texts: Sequence[str]) -> NDArray[np.uint32]:
    return np.frombuffer(
        b"".join(t.encode().rjust(4, b"\0") for t in texts), dtype=np.uint32
    ).copy()


#: The leading group of up to three whole-number digits, [0, 1000) then negated [1000, 2000).
_LEAD = _words([str(v) for v in range(1000)] + [f"-{v}" for v in range(1000)])
#: A group after the leading one: three digits with leading zeros.
_INNER = _words([f"{v:03d}" for v in range(1000)])
#: Three decimals with their point, and the first two of five.
_POINT3 = _words([f".{v:03d}" for v in range(1000)])
_POINT2 = _words([f".{v:02d}" for v in range(100)])
_G0, _G1, _Y, _E, _F, _NEWLINE = _words(["G0 X", "G1 X", " Y", " E", " F", "\n"]).tolist()


def _number_words(
    scaled: NDArray[np.float64], negative: NDArray[np.bool_], decimals: int
) -> NDArray[np.uint32]:
    """(n, words) the words of ``f"{v:.{decimals}f}"`` for each v = +/-scaled / 10**decimals.

    scaled (n,) : |v| times 10**decimals, whole numbers. negative (n,) : v's sign bit (so
    that -0.0004 is written "-0.000", as Python writes it). decimals : 3 or 5.
    """
    whole, frac = np.divmod(scaled.astype(np.int64), 10**decimals)
    groups = 1
    top = int(whole.max(initial=0))
    while top >= 1000**groups:
        groups += 1
    cols = []
    for g in range(groups - 1, -1, -1):  # most significant first
        power = 1000**g
        group = whole // power % 1000 if g else whole % 1000
        lead = _LEAD[group + 1000 * negative]
        if g == 0:
            cols.append(np.where(whole >= 1000, _INNER[group], lead) if groups > 1 else lead)
        else:  # empty until the number reaches this group
            word = np.where(whole >= 1000 * power, _INNER[group], lead)
            cols.append(np.where(whole >= power, word, 0).astype(np.uint32))
    if decimals == 3:
        cols.append(_POINT3[frac])
    else:
        high, low = np.divmod(frac, 1000)
        cols += [_POINT2[high], _INNER[low]]
    return np.stack(cols, axis=-1)


def _literal_words(text: str, width: int) -> NDArray[np.uint32]:
    """``text`` and its newline as rows of ``width`` words (NUL-padded)."""
    data = (text + "\n").encode()
    size = -(-len(data) // (4 * width)) * 4 * width
    return np.frombuffer(data.ljust(size, b"\0"), dtype=np.uint32).reshape(-1, width)


@dataclass(frozen=True)
class Route:
    """A travel written move by move (mm, mm/s): first down (or up) to ``level`` when it
    starts a layer, pulled back when ``retract``, lifted to ``lift[0]``, its legs, lowered to
    ``lift[1]``, and the filament pushed forward again.

    legs : [[x, y], ...] the points it goes through, its end last (its start not included).
    retract : (length mm, speed mm/s), or None.
    """

    legs: list[list[float]]
    lift: tuple[float, float] | None = None
    retract: tuple[float, float] | None = None
    level: float | None = None


@dataclass(frozen=True)
class Travels:
    """What :meth:`GcodeWriter.extrude_paths` writes before each path ``k``, in this order:
    ``before[k]`` (a line), the travel, ``after[k]`` (a line), then the moves.

    The travel is ``routes[k]`` when there is one (then ``legs[k]`` is 0), else a ``G0`` to
    each of the next ``legs[k]`` points of ``legs_xy`` (none: the nozzle is already there).
    legs (paths,) int. legs_xy (legs.sum(), 2) : mm. speed_mm_s, z_speed_mm_s : travel and
    lift speeds (mm/s).
    """

    legs: NDArray[np.int64]
    legs_xy: NDArray[np.float64]
    speed_mm_s: float
    z_speed_mm_s: float
    routes: Mapping[int, Route] = field(default_factory=dict)
    before: Mapping[int, str] = field(default_factory=dict)
    after: Mapping[int, str] = field(default_factory=dict)

    @classmethod
    def none(cls, paths: int) -> Travels:
        """No travel and no line before any of ``paths`` paths."""
        return cls(np.zeros(paths, dtype=np.int64), np.zeros((0, 2)), 0.0, 0.0)


class GcodeWriter:
    """Accumulates G-code lines. Positions in mm, speeds in mm/s (written as F in mm/min).

    relative_e : M83 (each E is a step) when True, M82 (E is the running total) when False.
    """

    def __init__(self, relative_e: bool = True) -> None:
        self._lines: list[str] = []
        self._relative = relative_e
        self._target_e = 0.0
        self._written_e = 0.0
        self._before_reset_e = 0.0  # filament written before the last G92 E0 (mm)
        self._feed: float | None = None
        self._z: float | None = None

    @property
    def filament_mm(self) -> float:
        """Filament pushed so far, as written in the file, across every ``G92 E0`` (mm)."""
        return self._before_reset_e + self._written_e

    def text(self) -> str:
        """The program so far, one command per line, ending in a newline."""
        return "\n".join(self._lines) + "\n"

    @staticmethod
    def line(command: str, comment: str = "") -> str:
        """``command`` with an optional trailing comment, as :meth:`raw` writes it."""
        return f"{command} ; {comment}" if comment else command

    def raw(self, command: str, comment: str = "") -> None:
        """Write ``command`` as is, with an optional trailing comment."""
        self._lines.append(self.line(command, comment))

    def comment(self, text: str) -> None:
        """Write a comment line."""
        self._lines.append(f";{text}")

    def extrusion_mode(self) -> None:
        """Write M83 or M82 and reset E to zero."""
        self._lines.append("M83 ; relative E" if self._relative else "M82 ; absolute E")
        self.reset_e()

    def reset_e(self, comment: str = "") -> None:
        """Write ``G92 E0``; the E total restarts at zero."""
        self._lines.append(self.line("G92 E0", comment))
        self._before_reset_e += self._written_e
        self._target_e = self._written_e = 0.0

    def restart(self) -> None:
        """Write ``G92 E0`` and forget the feed and Z: the lines from here on depend on
        nothing written before them, so they can be written apart and put after other lines
        (:meth:`extend`)."""
        self.reset_e("E restarts: the lines from here were written on their own")
        self._feed = self._z = None

    def extend(self, other: GcodeWriter) -> None:
        """Put the lines of ``other`` (which began with :meth:`restart`) after these, and go on
        from where it left E, F and Z."""
        if other._relative != self._relative:
            raise ValueError("cannot join relative-E lines to absolute-E lines")
        self._lines += other._lines
        self._before_reset_e += self._written_e + other._before_reset_e
        self._target_e, self._written_e = other._target_e, other._written_e
        self._feed, self._z = other._feed, other._z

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

    def _route(
        self, route: Route, speed_mm_s: float, z_speed_mm_s: float, e: tuple[float, float]
    ) -> None:
        """Travel along ``route`` at ``speed_mm_s``, moving Z at ``z_speed_mm_s``; ``e`` are
        the E its retraction writes, pulling and pushing (already reckoned)."""
        if route.level is not None:
            self.move_z(route.level, z_speed_mm_s)
        if route.retract is not None:
            self._lines.append(f"G1 E{e[0]:.5f}{self._f(route.retract[1])}")
        if route.lift is not None:
            self.move_z(route.lift[0], z_speed_mm_s)
        for x, y in route.legs:
            self.travel(x, y, speed_mm_s)
        if route.lift is not None:
            self.move_z(route.lift[1], z_speed_mm_s)
        if route.retract is not None:
            self._lines.append(f"G1 E{e[1]:.5f}{self._f(route.retract[1])}")

    def extrude(self, xy: ArrayLike, e_mm: ArrayLike, speed_mm_s: ArrayLike) -> None:
        """Extruding moves to ``xy`` (n, 2), pushing ``e_mm`` (n,) at ``speed_mm_s`` (n,).

        The E written for move i is the rounded running total after move i minus the rounded
        total before it (M83), or the rounded running total itself (M82).
        """
        pts = np.asarray(xy, dtype=float).reshape(-1, 2)
        e = np.asarray(e_mm, dtype=float).reshape(-1)
        speeds = np.broadcast_to(np.asarray(speed_mm_s, dtype=float), (len(e),))
        self.extrude_paths(pts, e, speeds, [0])

    def extrude_paths(
        self,
        xy: NDArray[np.float64],
        e_mm: NDArray[np.float64],
        speeds_mm_s: NDArray[np.float64],
        starts: Sequence[int] | NDArray[np.int64],
        travels: Travels | None = None,
    ) -> None:
        """The extruding moves of consecutive paths, E and F as :meth:`extrude` describes,
        each path after what ``travels`` puts before it (none when None).

        xy (n, 2), e_mm (n,), speeds_mm_s (n,) : every move's target (mm), filament (mm) and
        speed (mm/s), path ``k``'s from ``starts[k]`` on (``starts[0]`` is 0).

        E and F are computed for all the moves at once: the running total is a cumulative sum
        (the additions in file order, a retraction's pull and push among them) and the
        rounding is Python's (:func:`round_half_even`). F is written where it changes: within
        a path against the move before, at a path's start against whatever its travel left.
        """
        n = len(e_mm)
        if n == 0:
            return
        starts = np.asarray(starts, dtype=np.int64)
        t = travels if travels is not None else Travels.none(len(starts))
        routed = sorted(t.routes)
        # The filament of the moves and, before the moves of a path whose route retracts,
        # the pull and the push, in file order.
        pulls = [k for k in routed if t.routes[k].retract is not None]
        shift = np.zeros(n, dtype=np.int64)
        pull_at = starts[pulls] + 2 * np.arange(len(pulls))
        if pulls:
            np.add.at(shift, starts[pulls], 2)
            shift = np.cumsum(shift)
        added = np.empty(n + 2 * len(pulls))
        added[np.arange(n) + shift] = e_mm
        for j, k in enumerate(pulls):
            length = t.routes[k].retract[0]  # type: ignore[index]
            added[pull_at[j]], added[pull_at[j] + 1] = -length, length
        target = np.cumsum(np.concatenate(([self._target_e], added)))[1:]
        total = round_half_even(target, 5)
        if self._relative:
            value = round_half_even(total - np.concatenate(([self._written_e], total[:-1])), 5)
        else:
            value = total.copy()
        value[value == 0] = 0.0  # never "-0.00000"
        pull_e, push_e = value[pull_at].tolist(), value[pull_at + 1].tolist()
        pushed = {k: (pull_e[j], push_e[j]) for j, k in enumerate(pulls)}
        if pulls:
            value = value[np.arange(n) + shift]
        feed = round_half_even(np.asarray(speeds_mm_s, dtype=float) * 60.0, 3)

        # the feed each travel finds (that of the last move before it) and the one it leaves
        found = np.empty(len(starts))
        found[0] = np.nan if self._feed is None else self._feed  # nan: unlike any feed
        found[1:] = feed[starts[1:] - 1]
        travel_feed = round(t.speed_mm_s * 60.0, 3)
        left = np.where(t.legs > 0, travel_feed, found)
        # the other lines: (path, slot, text), slot 0 before the travel, 1 a route, 2 after
        others = [(k, 0, line) for k, line in t.before.items()]
        others += [(k, 2, line) for k, line in t.after.items()]
        if routed:  # written move by move from the feed each finds; Z follows in order
            lines = self._lines
            try:
                for k in routed:
                    self._lines = []
                    before = float(found[k])
                    self._feed = None if before != before else before
                    self._route(t.routes[k], t.speed_mm_s, t.z_speed_mm_s, pushed.get(k, (0, 0)))
                    left[k] = np.nan if self._feed is None else self._feed
                    if self._lines:
                        others.append((k, 1, "\n".join(self._lines)))
            finally:
                self._lines = lines
        has_f = np.empty(n, dtype=bool)
        has_f[1:] = feed[1:] != feed[:-1]
        has_f[starts] = feed[starts] != left
        travel_f = (t.legs > 0) & (found != travel_feed)
        self._lines.append(
            _layout(
                xy, value, feed, has_f, starts, t.legs, t.legs_xy, travel_f, travel_feed, others
            )
        )
        self._feed = float(feed[-1])
        self._target_e, self._written_e = float(target[-1]), float(total[-1])


def _layout(
    xy: NDArray[np.float64],
    e: NDArray[np.float64],
    feed: NDArray[np.float64],
    has_f: NDArray[np.bool_],
    starts: NDArray[np.int64],
    legs: NDArray[np.int64],
    legs_xy: NDArray[np.float64],
    travel_f: NDArray[np.bool_],
    travel_feed: float,
    others: list[tuple[int, int, str]],
) -> str:
    """The text of a block of paths: for each, its lines before the travel, the travel (its
    legs, or a route's lines), the lines after, then its moves.

    xy (n, 2), e (n,), feed (n,) : the moves' targets and the E and F they write (rounded).
    has_f (n,) : the move writes F. starts (paths,) : each path's first move. legs (paths,),
    legs_xy (m, 2) : its travel's legs. travel_f (paths,) : the travel's first leg writes F
    (``travel_feed``). others : (path, slot, text) the other lines, slot 0 before the
    travel, 1 a route, 2 after it.
    """
    n, m = len(e), len(legs_xy)
    # The numeric rows, moves first, then the legs; each a line of words
    # "G1 X" x " Y" y " E" e " F" f "\n", with no E on the legs and F only where written.
    points = np.concatenate((xy, legs_xy)).reshape(-1)
    xyw = _number_words(_rounded_scaled(np.abs(points), 3), np.signbit(points), 3)
    xyw = xyw.reshape(n + m, 2, -1)
    ew = _number_words(np.rint(np.abs(e) * 1e5), np.signbit(e), 5)
    first_leg = np.cumsum(legs) - legs
    with_f = np.concatenate((has_f, np.zeros(m, dtype=bool)))
    with_f[n + first_leg[travel_f]] = True
    f = np.concatenate((feed, np.full(m, travel_feed)))[with_f]
    fw = _number_words(np.rint(f * 1e3), np.signbit(f), 3)
    k = xyw.shape[2]
    e_at = 2 + 2 * k
    f_at = e_at + 1 + ew.shape[1]
    width = f_at + 1 + fw.shape[1] + 1
    num = np.zeros((n + m, width), dtype=np.uint32)
    num[:n, 0] = _G1
    num[n:, 0] = _G0
    num[:, 1 : 1 + k] = xyw[:, 0]
    num[:, 1 + k] = _Y
    num[:, 2 + k : e_at] = xyw[:, 1]
    num[:n, e_at] = _E
    num[:n, e_at + 1 : f_at] = ew
    num[with_f, f_at] = _F
    num[with_f, f_at + 1 : -1] = fw
    num[:, -1] = _NEWLINE

    # Each path's rows: [slot 0][legs or slot 1][slot 2][moves]; the other lines take as
    # many rows as they need.
    texts = [_literal_words(text, width) for _, _, text in others]
    rows = np.zeros((3, len(starts)), dtype=np.int64)
    rows[1] = legs
    for (k, slot, _), words in zip(others, texts, strict=True):
        rows[slot, k] += len(words)
    ahead = rows.sum(axis=0)
    counts = np.diff(np.append(starts, n))
    size = ahead + counts
    offset = np.cumsum(size) - size
    out = np.zeros((int(size[-1] + offset[-1]), width), dtype=np.uint32)
    out[np.repeat(offset + ahead - starts, counts) + np.arange(n)] = num[:n]
    out[np.repeat(offset + rows[0] - first_leg, legs) + np.arange(m)] = num[n:]
    for (k, slot, _), words in zip(others, texts, strict=True):
        at = int(offset[k] + rows[:slot, k].sum())
        out[at : at + len(words)] = words
    flat = out.view(np.uint8).reshape(-1)
    return flat[flat != 0].tobytes().decode()[:-1]
