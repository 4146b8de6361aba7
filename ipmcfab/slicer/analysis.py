"""G-code analysis (``ipmcfab gcode-info``): what a program does, read from the file alone.

Understands G0/G1 (absolute or relative XYZ, M82/M83 extrusion, G92), the heater commands
M104/M109/M140/M190, and ``;TYPE:`` comments (written by ipmcfab, PrusaSlicer and Cura) to
tell prime lines and skirts from the part. Works on any slicer's output.
"""

from __future__ import annotations

import contextlib
import math
import re
import warnings
from collections import Counter
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import SliceError
from ipmcfab.slicer.flow import filament_area_mm2

__all__ = ["Moves", "GcodeInfo", "ToolInfo", "parse_moves", "analyze_gcode", "AUXILIARY_ROLES"]


#: Largest magnitude of a number in a command (mm, mm/min, deg C). assumption: a kilometre;
#: no printer moves, feeds or heats anywhere near it, and beyond it float sums of moves lose
#: the 1e-5 mm a step is written to (1e308 would overflow to inf).
MAX_WORD = 1e6


def _words(text: str, line: int) -> dict[str, float]:
    """The words of one G-code command after its head: letter -> number.

    Words are separated by white space, as every slicer writes them; ``float`` reads each
    number, so exponents (``E1e-3``, upper-cased to ``E1E-3``) are read right. A word whose
    number does not parse is ignored, as firmware ignores it; one that parses to a number no
    machine could mean (not finite, or beyond :data:`MAX_WORD`) is refused with its line.
    """
    words: dict[str, float] = {}
    for token in text.split():
        try:
            value = float(token[1:])
        except ValueError:
            continue
        if not math.isfinite(value) or abs(value) > MAX_WORD:
            what = "not a finite number" if not math.isfinite(value) else f"beyond {MAX_WORD:g}"
            raise SliceError(f"line {line}: {token} is {what}: no printer can follow it")
        words[token[0]] = value
    return words


#: ``;TYPE:`` names (lower case, substrings) of extrusions that are not part of the part.
AUXILIARY_ROLES = ("prime", "skirt", "brim", "wipe", "purge")

_LEFT_OUT = re.compile(r"^;\s*(left_out_(?:mm2|mm3|layers|bbox_mm))\s*=(.*)$")

_HEADER = re.compile(
    r"^;\s*(filament_diameter(?:_mm)?|density_g_cm3|filament_density)\s*=\s*([0-9.]+)"
)
#: ipmcfab's two-tool header: ``; tool_density_g_cm3 = 0:2,1:2.15`` and the heating rate.
_TOOL_HEADER = re.compile(r"^;\s*(tool_density_g_cm3|heat_rate_c_per_s)\s*=\s*(\S+)")
_TOOL = re.compile(r"^T(\d+)$")
#: A comment that may be one of the three headers above (the rest are skipped unread).
_ANY_HEADER = re.compile(r";\s*(?:filament_d|density_g|left_out_|tool_density|heat_rate)")


@dataclass(frozen=True)
class Moves:
    """Every G0/G1 move of a program, in file order (arrays of shape (n,)).

    x0, y0, z0 -> x1, y1, z1 : start and end (mm).  de : extruder step (mm, + pushes).
    feed_mm_s : speed of the move.  role : index into ``roles`` of the current ``;TYPE:``.
    """

    x0: NDArray[np.float64]
    y0: NDArray[np.float64]
    z0: NDArray[np.float64]
    x1: NDArray[np.float64]
    y1: NDArray[np.float64]
    z1: NDArray[np.float64]
    de: NDArray[np.float64]
    feed_mm_s: NDArray[np.float64]
    role: NDArray[np.int64]
    roles: tuple[str, ...]
    tool: NDArray[np.int64] | None = None

    @property
    def xy_length_mm(self) -> NDArray[np.float64]:
        """(n,) XY length of each move (mm)."""
        return np.asarray(np.hypot(self.x1 - self.x0, self.y1 - self.y0), dtype=float)

    @property
    def auxiliary(self) -> NDArray[np.bool_]:
        """(n,) True for moves in a prime line, skirt or brim."""
        aux = np.array(
            [any(a in r.lower() for a in AUXILIARY_ROLES) for r in self.roles] or [False]
        )
        return np.asarray(aux[self.role], dtype=bool)


@dataclass(frozen=True)
class ToolInfo:
    """What one tool (``T<n>``) of a multi-tool program does (as :class:`GcodeInfo`'s fields).

    changes_into : tool changes that select it. layers : layers it extrudes in.
    standby_temp_c : lowest set point it was given while another tool printed (None: never).
    reheat_wait_s : upper bound of its ``M109`` waits, from its set point before each wait at
        the header's ``heat_rate_c_per_s`` (it may not have cooled all the way).
    """

    tool: int
    layers: int
    filament_mm: float
    filament_mm3: float
    filament_g: float | None
    part_mm3: float
    auxiliary_mm3: float
    estimated_time_s: float
    max_nozzle_temp_c: float
    standby_temp_c: float | None
    max_volumetric_flow_mm3_s: float
    max_filament_feed_mm_s: float
    changes_into: int
    reheat_wait_s: float


@dataclass(frozen=True)
class GcodeInfo:
    """Summary of a program (lengths mm, volumes mm^3, mass g, time s, temperatures deg C).

    left_out_* : what the header says was left out of the part (features narrower than the
    minimum bead; see :class:`~ipmcfab.slicer.leftout.LeftOut`); None when nothing was, or
    when another slicer wrote the file.
    """

    layers: int
    filament_mm: float
    filament_mm3: float
    filament_g: float | None
    part_mm3: float
    estimated_time_s: float
    bbox_min_mm: tuple[float, float, float]
    bbox_max_mm: tuple[float, float, float]
    max_nozzle_temp_c: float
    max_bed_temp_c: float
    max_volumetric_flow_mm3_s: float
    max_filament_feed_mm_s: float
    retractions: int
    filament_diameter_mm: float
    left_out_mm2: float | None = None
    left_out_mm3: float | None = None
    left_out_layers: tuple[int, int] | None = None
    left_out_bbox_mm: tuple[float, ...] | None = None
    tools: tuple[ToolInfo, ...] | None = None
    tool_changes: int | None = None
    max_tool_changes_per_layer: int | None = None

    def as_dict(self) -> dict[str, Any]:
        """Plain dict for JSON output (the tool fields only for a multi-tool program)."""
        out = asdict(self)
        if self.tools is None:
            for key in ("tools", "tool_changes", "max_tool_changes_per_layer"):
                out.pop(key)
        return out


def parse_moves(text: str) -> tuple[Moves, dict[str, Any]]:
    """Parse ``text`` into :class:`Moves` and the heater/header facts found.

    The returned dict has ``max_nozzle_temp_c``, ``max_bed_temp_c`` and, when the header
    gives them, ``filament_diameter_mm``, ``density_g_cm3`` and ``left_out`` (the
    :class:`GcodeInfo` ``left_out_*`` fields as a dict).

    Plain move lines (see :func:`_scan_moves`) are read in bulk; every other line, and every
    line of a text the scan cannot take, is read one by one (:func:`_read_lines`). Both give
    the same numbers; positions, extrusion and the heater waits are then worked out from the
    rows in file order (:func:`_moves_from`).
    """
    if "\r\n" in text:
        text = text.replace("\r\n", "\n")  # the same lines (str.splitlines)
    if any(c in text for c in _OTHER_BREAKS):
        text = "\n".join(text.splitlines())  # the same lines, split at \n only
    scan = None
    with contextlib.suppress(UnicodeEncodeError):  # lone surrogates: line by line
        data = text.encode()
        scan = _scan_in_chunks(data)
    if scan is None:
        lines = text.splitlines()
        plain = np.zeros(len(lines), dtype=bool)
        values = np.full((len(lines), 5), np.nan)
        record = _read_lines(enumerate(lines))
    else:
        starts, ends, plain, values = scan
        others = np.flatnonzero(~plain)
        record = _read_lines(
            (i, data[a:b].decode())
            for i, a, b in zip(
                others.tolist(), starts[others].tolist(), ends[others].tolist(), strict=True
            )
        )
    is_move = plain
    if record.moves:
        general = np.array([i for i, *_ in record.moves], dtype=np.int64)
        values[general] = np.array([words for _, *words in record.moves], dtype=float)
        is_move = plain.copy()
        is_move[general] = True
    return _moves_from(np.flatnonzero(is_move), values[is_move], record)


#: Byte classes of a plain move line (:func:`_scan_moves`); X Y Z E F are _AXIS.._AXIS + 4.
_OTHER, _DIGIT, _DOT, _MINUS, _AXIS, _SPACE, _NEWLINE, _G = 0, 1, 2, 3, 4, 9, 10, 11
#: Line breaks of ``str.splitlines`` that the scan does not split at (it takes only \n).
_OTHER_BREAKS = "\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"


def _tables() -> tuple[bytes, bytes]:
    """``bytes.translate`` tables: byte -> its class; 16 * class a + class b -> 1 when b may
    not follow a in a plain move line."""
    cls = np.full(256, _OTHER, dtype=np.uint8)
    cls[ord("0") : ord("9") + 1] = _DIGIT
    cls[[ord("."), ord("-"), ord(" "), ord("\n"), ord("G")]] = _DOT, _MINUS, _SPACE, _NEWLINE, _G
    cls[[ord(c) for c in "XYZEF"]] = range(_AXIS, _AXIS + 5)
    ok = np.zeros((16, 16), dtype=bool)
    axes = list(range(_AXIS, _AXIS + 5))
    ok[_SPACE, axes] = True
    ok[np.ix_(axes, [_DIGIT, _DOT, _MINUS])] = True
    ok[_MINUS, [_DIGIT, _DOT]] = True
    ok[_DIGIT, [_DIGIT, _DOT, _SPACE, _NEWLINE]] = True
    ok[_DOT, _DIGIT] = True
    ok[_G, _DIGIT] = True
    ok[_NEWLINE, :] = True  # the next line is judged on its own
    return cls.tobytes(), (~ok).astype(np.uint8).tobytes()


_CLASS_OF, _FAULT = _tables()


#: Bytes of text :func:`_scan_moves` takes at a time. measured on a 17 MB program (550 000
#: lines): its dozen whole-text temporaries, fresh from the kernel, page-faulted for 1.07 s
#: of system time beside 0.5 s of user time; in pieces of 1 MiB the pieces reuse the same
#: memory (0.06 s of system time, 0.54 s in all); 4 MiB took 0.60 s, 256 KiB still
#: faulted (1.36 s). The 20 mm sphere's 45 000 lines take 0.03-0.04 s whatever the size.
SCAN_CHUNK_BYTES = 1 << 20


def _scan_in_chunks(
    data: bytes,
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.bool_], NDArray[np.float64]] | None:
    """:func:`_scan_moves` over ``data`` a piece of whole lines at a time, joined."""
    pieces = []
    start = 0
    while start < len(data):
        stop = data.find(b"\n", start + SCAN_CHUNK_BYTES) + 1 or len(data)
        scan = _scan_moves(data[start:stop])
        if scan is None:
            return None
        starts, ends, plain, values = scan
        pieces.append((starts + start, ends + start, plain, values))
        start = stop
    if len(pieces) == 1:
        return pieces[0]
    if not pieces:
        return _scan_moves(data)
    return (
        np.concatenate([p[0] for p in pieces]),
        np.concatenate([p[1] for p in pieces]),
        np.concatenate([p[2] for p in pieces]),
        np.concatenate([p[3] for p in pieces]),
    )


def _scan_moves(
    data: bytes,
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.bool_], NDArray[np.float64]] | None:
    """The lines of ``data`` (UTF-8, lines ending in \\n only) and the plain moves among them.

    A plain move is ``G0`` or ``G1`` and then words ``<letter><number>`` one space apart, the
    letters X Y Z E F (each at most once, in any order) and the numbers ``-?[0-9.]*[0-9]``
    within :data:`MAX_WORD`: the lines slicers write. For them :func:`_words` could only
    answer what this does, so they are read in bulk.

    Returns (starts, ends, plain, values): byte offsets of each line and of its end, whether
    it is a plain move, and its X Y Z E F (nan where absent; rows of plain moves only).
    None for a number like ``1.2.3``: the caller then reads the text line by line.
    """
    if not data.endswith(b"\n"):
        data += b"\n"  # the same lines (str.splitlines), each ending in \n
    text = np.frombuffer(data, dtype=np.uint8)
    cls = np.frombuffer(data.translate(_CLASS_OF), dtype=np.uint8)
    last = len(text) - 1
    ends = np.flatnonzero(text == ord("\n"))
    starts = np.concatenate(([0], ends[:-1] + 1))
    second = text[np.minimum(starts + 1, last)]
    third = text[np.minimum(starts + 2, last)]
    plain = (text[starts] == ord("G")) & ((second == ord("0")) | (second == ord("1")))
    plain &= (third == ord(" ")) | (third == ord("\n"))
    pairs = cls[:-1] << np.uint8(4)
    pairs |= cls[1:]
    faults = np.flatnonzero(np.frombuffer(pairs.tobytes().translate(_FAULT), dtype=np.bool_))
    plain[np.searchsorted(ends, faults)] = False
    inside = np.repeat(plain, ends - starts + 1)  # the words of plain lines, G0/G1 left out
    inside[starts[plain]] = False
    inside[starts[plain] + 1] = False
    numeric = inside & (cls - np.uint8(_DIGIT) < 3)  # digits, dots and minus signs
    letters = np.flatnonzero(inside & (cls - np.uint8(_AXIS) < 5))
    digits = text * numeric
    digits += np.uint8(ord(" ")) * ~numeric
    if len(letters) == 0:  # no words at all: numpy would find no number to read
        return starts, ends, plain, np.full((len(starts), 5), np.nan)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy < 2.3 warns where newer ones raise
            # the same correctly rounded reading of the digits as float() (PyOS_string_to_double)
            numbers = np.fromstring(digits.tobytes(), sep=" ")
    except (ValueError, DeprecationWarning):  # two dots in a number: read line by line
        return None
    if len(numbers) != len(letters):  # pragma: no cover - each letter has one number
        return None
    line = np.searchsorted(ends, letters)
    axis = (cls[letters] - np.uint8(_AXIS)).astype(np.intp)
    if len(line):  # a letter twice in a line: the general path (the last wins) rewrites the row
        first = np.flatnonzero(np.concatenate(([True], line[1:] != line[:-1])))
        bits = np.left_shift(1, axis)
        twice = np.add.reduceat(bits, first) != np.bitwise_or.reduceat(bits, first)
        plain[line[first[twice]]] = False
    plain[line[~(np.abs(numbers) <= MAX_WORD)]] = False  # refused by the general path
    values = np.full((len(starts), 5), np.nan)
    values.ravel()[line * 5 + axis] = numbers
    return starts, ends, plain, values


@dataclass
class _Record:
    """What :func:`_read_lines` found, each item with the index of its line."""

    facts: dict[str, Any]
    left_out: dict[str, str]
    roles: dict[str, int]
    moves: list[tuple[int, float, float, float, float, float]]  # X Y Z E F, nan: absent
    role_marks: list[tuple[int, int]]
    tool_marks: list[tuple[int, int]]
    mode_marks: list[tuple[int, bool, bool]]  # (line, absolute XYZ, absolute E)
    e_resets: list[tuple[int, float]]
    heaters: list[tuple[int, str, int, float, bool, float]]  # line, head, tool, C, T given, rate
    changes: list[tuple[int, int]]  # (tool selected, line)


def _read_lines(lines: Iterable[tuple[int, str]]) -> _Record:
    """Read lines one by one (index, text): everything but the positions and the clock."""
    nan = math.nan
    rec = _Record(
        facts={"max_nozzle_temp_c": 0.0, "max_bed_temp_c": 0.0},
        left_out={},
        roles={"": 0},
        moves=[],
        role_marks=[],
        tool_marks=[],
        mode_marks=[],
        e_resets=[],
        heaters=[],
        changes=[],
    )
    facts, roles = rec.facts, rec.roles
    abs_xyz, abs_e = True, True
    tool = 0
    for index, raw in lines:
        line = raw.strip()
        if not line:
            continue
        number = index + 1
        if line[0] == ";":
            if line.startswith(";TYPE:"):
                rec.role_marks.append((index, roles.setdefault(line[6:].strip(), len(roles))))
            elif _ANY_HEADER.match(line):
                m = _HEADER.match(line)
                if m:
                    key = "density_g_cm3" if "density" in m.group(1) else "filament_diameter_mm"
                    with contextlib.suppress(ValueError):  # "1.2.3": not a number, ignored
                        facts.setdefault(key, float(m.group(2)))
                m = _LEFT_OUT.match(line)
                if m:
                    rec.left_out.setdefault(m.group(1), m.group(2).strip())
                m = _TOOL_HEADER.match(line)
                if m:
                    facts.setdefault(m.group(1), m.group(2))
            continue
        code = line.split(";", 1)[0].upper()
        head = code.split(None, 1)[0] if code else ""
        if head in ("G0", "G1"):
            w = _words(code[len(head) :], number)
            rec.moves.append(
                (
                    index,
                    w.get("X", nan),
                    w.get("Y", nan),
                    w.get("Z", nan),
                    w.get("E", nan),
                    w.get("F", nan),
                )
            )
        elif head == "G92":
            words = _words(code[3:], number)
            if "E" in words:
                rec.e_resets.append((index, words["E"]))
        elif head in ("G90", "G91", "M82", "M83"):
            if head in ("G90", "G91"):
                abs_xyz = abs_e = head == "G90"
            else:
                abs_e = head == "M82"
            rec.mode_marks.append((index, abs_xyz, abs_e))
        elif head in ("M104", "M109", "M140", "M190"):
            words = _words(code[len(head) :], number)
            temp = words.get("S", words.get("R", 0.0))
            key = "max_bed_temp_c" if head in ("M140", "M190") else "max_nozzle_temp_c"
            facts[key] = max(facts[key], temp)
            if head in ("M104", "M109"):
                which = int(words.get("T", tool))
                rec.heaters.append((index, head, which, temp, "T" in words, _rate(facts)))
        elif _TOOL.match(head):
            new = int(head[1:])
            if new != tool:
                rec.changes.append((new, index))
            tool = new
            rec.tool_marks.append((index, tool))
    return rec


def _at(
    rows: NDArray[np.intp], marks: list[tuple[Any, ...]], column: int, initial: Any
) -> NDArray[Any]:
    """(n,) the value a mark set (column of the last mark before each row's line), else initial."""
    if not marks:
        return np.full(len(rows), initial)
    where = np.array([m[0] for m in marks], dtype=np.int64)
    value = np.array([m[column] for m in marks])
    k = np.searchsorted(where, rows) - 1
    return np.where(k >= 0, value[k], initial)


def _fill(
    values: NDArray[np.float64], given: NDArray[np.bool_], initial: float
) -> NDArray[np.float64]:
    """(n,) each row's value, or the last given one before it (initial before the first)."""
    last = np.where(given, np.arange(len(values)), -1)
    np.maximum.accumulate(last, out=last)
    return np.where(last >= 0, values[last], initial)


def _axis(given: NDArray[np.float64], absolute: NDArray[np.bool_]) -> NDArray[np.float64]:
    """(n,) one coordinate after each move from the words given (nan: absent) and the mode.

    Absolute: the number (+ 0, so -0 reads 0, as the general path adds it). Relative: added
    to the position in file order, the same float additions as one at a time.
    """
    present = ~np.isnan(given)
    if absolute.all():
        return _fill(given + 0.0, present, 0.0)
    reached = given + 0.0
    cuts = np.flatnonzero(np.diff(absolute)) + 1
    position = 0.0
    for a, b in zip(_after(0, cuts), _after(cuts, len(given)), strict=True):
        mine = np.flatnonzero(present[a:b]) + a
        if not len(mine):
            continue
        if not absolute[a]:
            reached[mine] = np.cumsum(_after(position, given[mine]))[1:]
        position = float(reached[mine[-1]])
    return _fill(reached, present, 0.0)


def _extrusion(
    given: NDArray[np.float64],
    absolute: NDArray[np.bool_],
    rows: NDArray[np.intp],
    resets: list[tuple[int, float]],
) -> NDArray[np.float64]:
    """(n,) extruder step of each move (mm) from its E word (nan: absent), mode and G92 resets.

    Relative: the word. Absolute: the word less the extruder position before it, which the
    last absolute word, G92 or run of relative words (added in file order) left.
    """
    present = ~np.isnan(given)
    de = np.where(present, given, 0.0)
    if not (present & absolute).any():
        return de
    moved = np.flatnonzero(present)
    reset_at = np.array([i for i, _ in resets], dtype=np.intp)
    # the E words and the resets in file order (they are on different lines)
    at_move = np.arange(len(moved)) + np.searchsorted(reset_at, rows[moved])
    at_reset = np.arange(len(reset_at)) + np.searchsorted(rows[moved], reset_at)
    value = np.empty(len(moved) + len(reset_at))
    value[at_move] = given[moved]
    value[at_reset] = [e for _, e in resets]
    kind = np.full(len(value), 2, dtype=np.int8)  # 0 relative word, 1 absolute word, 2 reset
    kind[at_move] = absolute[moved]
    after = value.copy()  # extruder position after each; runs of relative words added up
    relative = kind == 0
    cuts = np.flatnonzero(np.diff(relative.astype(np.int8))) + 1
    for a, b in zip(_after(0, cuts), _after(cuts, len(kind)), strict=True):
        if relative[a]:
            after[a:b] = np.cumsum(_after(after[a - 1] if a > 0 else 0.0, value[a:b]))[1:]
    step = np.where(kind == 1, value - _after(0.0, after[:-1]), value)
    de[moved] = step[at_move]
    return de


def _after(head: Any, tail: Any) -> NDArray[Any]:
    """head and then tail, as one array (either may be a number or an array)."""
    return np.concatenate((np.atleast_1d(head), np.atleast_1d(tail)))


def _moves_from(
    rows: NDArray[np.intp], words: NDArray[np.float64], rec: _Record
) -> tuple[Moves, dict[str, Any]]:
    """:class:`Moves` and the facts, from every move's line index and X Y Z E F words."""
    abs_xyz = _at(rows, rec.mode_marks, 1, True).astype(bool)
    abs_e = _at(rows, rec.mode_marks, 2, True).astype(bool)
    x1, y1, z1 = (_axis(words[:, k], abs_xyz) for k in range(3))
    de = _extrusion(words[:, 3], abs_e, rows, rec.e_resets)
    feed_mm_s = _fill(words[:, 4] / 60.0, ~np.isnan(words[:, 4]), 0.0)
    moves = Moves(
        x0=_after(0.0, x1[:-1]) if len(x1) else x1,
        y0=_after(0.0, y1[:-1]) if len(y1) else y1,
        z0=_after(0.0, z1[:-1]) if len(z1) else z1,
        x1=x1,
        y1=y1,
        z1=z1,
        de=de,
        feed_mm_s=feed_mm_s,
        role=_at(rows, rec.role_marks, 1, 0).astype(np.int64),
        roles=tuple(sorted(rec.roles, key=rec.roles.__getitem__)),
        tool=_at(rows, rec.tool_marks, 1, 0).astype(np.int64),
    )
    facts = rec.facts
    facts["tool_changes"] = [
        (new, float(z1[k - 1]) if k else 0.0)
        for new, k in zip(
            [new for new, _ in rec.changes],
            np.searchsorted(rows, [i for _, i in rec.changes]).tolist(),
            strict=True,
        )
    ]
    facts["standby"], facts["reheat_rise_c"], facts["tool_max_c"] = _heaters(
        rec.heaters, _Clock(moves, rows)
    )
    if rec.left_out:
        facts["left_out"] = _left_out(rec.left_out)
    return moves, facts


class _Clock:
    """Seconds of moves before a line, summed in file order as the move times are."""

    def __init__(self, moves: Moves, rows: NDArray[np.intp]) -> None:
        self.moves, self.rows = moves, rows
        self.sums: list[float] = []  # running sum after each move, as far as asked

    def before(self, line: int) -> float:
        k = int(np.searchsorted(self.rows, line))
        done = len(self.sums)
        if k > done:
            m = self.moves
            start = np.column_stack((m.x0[done:k], m.y0[done:k], m.z0[done:k])).tolist()
            end = np.column_stack((m.x1[done:k], m.y1[done:k], m.z1[done:k])).tolist()
            step = np.array(list(map(math.dist, start, end)), dtype=float)
            step = np.where(step != 0, step, np.abs(m.de[done:k]))
            feed = m.feed_mm_s[done:k]
            with np.errstate(divide="ignore", invalid="ignore"):
                term = np.where(feed > 0, step / feed, 0.0)
            self.sums += np.cumsum(_after(self.sums[-1] if done else 0.0, term))[1:].tolist()
        return self.sums[k - 1] if k else 0.0


def _heaters(
    heaters: list[tuple[int, str, int, float, bool, float]], clock: _Clock
) -> tuple[dict[int, float], dict[int, float], dict[int, float]]:
    """(standby, reheat rise, hottest) per tool from the M104/M109 commands in file order.

    A wait (M109) climbs what is left of a preheat (an M104 up, earlier) after the moves
    between them at the header's heating rate, or the rise over the last set point.
    """
    setpoint: dict[int, float] = {}
    standby: dict[int, float] = {}
    waits: dict[int, float] = {}
    hottest: dict[int, float] = {}
    heating: dict[int, tuple[float, float]] = {}  # tool -> (clock at the M104 up, degrees)
    for line, head, which, temp, named, rate in heaters:
        rise = max(0.0, temp - setpoint.get(which, temp))
        if head == "M109":
            now = clock.before(line)
            start, climb = heating.pop(which, (now, 0.0))
            left = max(0.0, climb - rate * (now - start)) if rate > 0 else climb
            waits[which] = waits.get(which, 0.0) + max(rise, left)
        elif rise > 0:
            heating[which] = (clock.before(line), rise)
        elif named and 0 < temp < hottest.get(which, 0.0):
            standby[which] = min(standby.get(which, temp), temp)
        setpoint[which] = temp
        hottest[which] = max(hottest.get(which, 0.0), temp)
    return standby, waits, hottest


def _left_out(values: dict[str, str]) -> dict[str, Any] | None:
    """The ``left_out_*`` header values as numbers, or None when they do not parse."""
    try:
        first, _, last = values["left_out_layers"].partition("-")
        box = tuple(float(v) for v in values["left_out_bbox_mm"].split(","))
        area, volume = float(values["left_out_mm2"]), float(values["left_out_mm3"])
        layers = (int(first), int(last))
    except (KeyError, ValueError):
        return None
    if len(box) != 4 or not all(math.isfinite(v) for v in (area, volume, *box)):
        return None
    return {
        "left_out_mm2": area,
        "left_out_mm3": volume,
        "left_out_layers": layers,
        "left_out_bbox_mm": box,
    }


def analyze_gcode(
    text: str,
    filament_diameter_mm: float | None = None,
    density_g_cm3: float | None = None,
) -> GcodeInfo:
    """Summarise a G-code program.

    filament_diameter_mm, density_g_cm3 : taken from the file's header when not given
        (ipmcfab and PrusaSlicer write them); the diameter falls back to 1.75 mm and the mass
        is None without a density.
    Time is the sum of move length over feed (no acceleration), so it is a lower bound.
    Raises :class:`SliceError` when the text holds no moves.
    """
    moves, facts = parse_moves(text)
    if len(moves.de) == 0:
        raise SliceError("no G0/G1 moves in the G-code: is it a G-code file?")
    # A header value outside the ranges a printer or material file allows is not believed.
    header_dia = facts.get("filament_diameter_mm", 1.75)
    dia = filament_diameter_mm or (header_dia if 0.5 < header_dia <= 5 else 1.75)
    header_density = facts.get("density_g_cm3", 0.0)
    density = density_g_cm3 or (header_density if 0 < header_density <= 5 else None)
    area = filament_area_mm2(dia)
    xy = moves.xy_length_mm
    dz = np.abs(moves.z1 - moves.z0)
    dist = np.sqrt(xy**2 + dz**2)
    dist = np.where(dist > 0, dist, np.abs(moves.de))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(moves.feed_mm_s > 0, dist / moves.feed_mm_s, 0.0)
        printing = (moves.de > 0) & (xy > 0)
        flow = np.where(printing, moves.de * area / np.where(t > 0, t, np.inf), 0.0)
        feed = np.where(printing, moves.de / np.where(t > 0, t, np.inf), 0.0)
    z_print = np.round(moves.z1[printing], 4)
    # Distinct values by sorting or sets, here and below: np.unique imports numpy.ma (9 ms of
    # every command that reads G-code, measured).
    layers = int(np.count_nonzero(np.diff(np.sort(z_print)))) + 1 if len(z_print) else 0
    reached = (moves.x1, moves.y1, moves.z1)
    lo, hi = [a.min() for a in reached], [a.max() for a in reached]
    filament = float(moves.de.sum())
    retract = (moves.de < 0) & (xy == 0)
    part = float(moves.de[~moves.auxiliary & (xy > 0)].sum()) * area
    tools = _tool_infos(moves, facts, t, flow, feed, printing, area, xy)
    changes = facts["tool_changes"]
    per_layer = Counter(np.round([z for _, z in changes], 4).tolist()).values()
    return GcodeInfo(
        layers=layers,
        filament_mm=filament,
        filament_mm3=filament * area,
        filament_g=None if density is None else filament * area * density / 1000.0,
        part_mm3=part,
        estimated_time_s=float(t.sum()),
        bbox_min_mm=(float(lo[0]), float(lo[1]), float(lo[2])),
        bbox_max_mm=(float(hi[0]), float(hi[1]), float(hi[2])),
        max_nozzle_temp_c=facts["max_nozzle_temp_c"],
        max_bed_temp_c=facts["max_bed_temp_c"],
        max_volumetric_flow_mm3_s=float(flow.max()) if flow.size else 0.0,
        max_filament_feed_mm_s=float(feed.max()) if feed.size else 0.0,
        retractions=int(retract.sum()),
        filament_diameter_mm=float(dia),
        **(facts.get("left_out") or {}),
        tools=tools,
        tool_changes=None if tools is None else len(changes),
        max_tool_changes_per_layer=None if tools is None else int(max(per_layer, default=0)),
    )


def _rate(facts: dict[str, Any]) -> float:
    """The header's heat_rate_c_per_s (C/s), 0 when absent or not a number."""
    try:
        value = float(facts.get("heat_rate_c_per_s", "0"))
    except ValueError:
        return 0.0
    return value if math.isfinite(value) and value > 0 else 0.0


def _tool_densities(text: str | None) -> dict[int, float]:
    out: dict[int, float] = {}
    for item in (text or "").split(","):
        key, _, value = item.partition(":")
        with contextlib.suppress(ValueError):
            density = float(value)
            if 0 < density <= 5:
                out[int(key)] = density
    return out


def _tool_infos(
    moves: Moves,
    facts: dict[str, Any],
    t: NDArray[np.float64],
    flow: NDArray[np.float64],
    feed: NDArray[np.float64],
    printing: NDArray[np.bool_],
    area: float,
    xy: NDArray[np.float64],
) -> tuple[ToolInfo, ...] | None:
    """Per-tool figures of a program that selects more than one tool, else None."""
    assert moves.tool is not None
    if not facts["tool_changes"] and (moves.tool.min() == moves.tool.max()):
        return None  # no change of tool: every move is T0's (analyze_gcode has moves)
    used = sorted(set(moves.tool.tolist()) | {c for c, _ in facts["tool_changes"]})
    if len(used) < 2:
        return None
    densities = _tool_densities(facts.get("tool_density_g_cm3"))
    try:
        rate = float(facts.get("heat_rate_c_per_s", "nan"))
    except ValueError:
        rate = math.nan
    out = []
    aux = moves.auxiliary
    for n in used:
        mine = moves.tool == n
        filament = float(moves.de[mine].sum())
        density = densities.get(n)
        rise = facts["reheat_rise_c"].get(n, 0.0)
        extruding = mine & printing
        out.append(
            ToolInfo(
                tool=n,
                layers=len(set(np.round(moves.z1[extruding], 4).tolist())),
                filament_mm=filament,
                filament_mm3=filament * area,
                filament_g=None if density is None else filament * area * density / 1000.0,
                part_mm3=float(moves.de[mine & ~aux & (xy > 0)].sum()) * area,
                auxiliary_mm3=float(moves.de[mine & aux & (xy > 0)].sum()) * area,
                estimated_time_s=float(t[mine].sum()),
                max_nozzle_temp_c=facts["tool_max_c"].get(n, 0.0),
                standby_temp_c=facts["standby"].get(n),
                max_volumetric_flow_mm3_s=float(flow[mine].max()) if mine.any() else 0.0,
                max_filament_feed_mm_s=float(feed[mine].max()) if mine.any() else 0.0,
                changes_into=sum(1 for c, _ in facts["tool_changes"] if c == n),
                reheat_wait_s=rise / rate if rate > 0 else math.nan,
            )
        )
    return tuple(out)
