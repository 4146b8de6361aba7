"""The bulk reading of plain move lines gives what reading every line one by one gives.

``parse_moves`` reads the lines slicers write (``G1 X.. Y.. E..``) in bulk with numpy and
works positions, extrusion and the heater clock out afterwards. The oracle here reads the
program the plain way, one line and one float addition at a time, as firmware would; the two
must agree bit for bit on programs mixing plain lines with every other form a file may hold.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ipmcfab.errors import SliceError
from ipmcfab.slicer.analysis import MAX_WORD, parse_moves

FIELDS = ("x0", "y0", "z0", "x1", "y1", "z1", "de", "feed_mm_s", "role", "tool")


def oracle(text: str) -> tuple[list[tuple[float, ...]], tuple[str, ...], dict[str, Any]]:
    """Rows (x0 y0 z0 x1 y1 z1 de feed role tool), roles and heater facts, line by line."""
    rows: list[tuple[float, ...]] = []
    roles = {"": 0}
    role = tool = 0
    x = y = z = e = feed = clock = rate = 0.0
    abs_xyz = abs_e = True
    setpoint: dict[int, float] = {}
    waits: dict[int, float] = {}
    heating: dict[int, tuple[float, float]] = {}
    nozzle, changes = 0.0, []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if line.startswith(";TYPE:"):
            role = roles.setdefault(line[6:].strip(), len(roles))
        m = re.match(r";\s*heat_rate_c_per_s\s*=\s*(\S+)", line)
        if m and not rate:
            rate = float(m.group(1))
        parts = line.split(";", 1)[0].upper().split()
        if not parts:
            continue
        head, words = parts[0], {}
        for token in (
            parts[1:] if head in ("G0", "G1", "G92", "M104", "M109", "M140", "M190") else []
        ):
            try:
                value = float(token[1:])
            except ValueError:
                continue
            if not -MAX_WORD <= value <= MAX_WORD:
                what = "beyond 1e+06" if math.isfinite(value) else "not a finite number"
                raise SliceError(f"line {number}: {token} is {what}: no printer can follow it")
            words[token[0]] = value
        if head in ("G0", "G1"):
            nx, ny, nz = (
                words[k] + (0 if abs_xyz else old) if k in words else old
                for k, old in (("X", x), ("Y", y), ("Z", z))
            )
            de = 0.0
            if "E" in words:
                de = words["E"] - e if abs_e else words["E"]
                e = words["E"] if abs_e else e + words["E"]
            feed = words["F"] / 60.0 if "F" in words else feed
            rows.append((x, y, z, nx, ny, nz, de, feed, role, tool))
            if feed > 0:
                clock += (math.dist((x, y, z), (nx, ny, nz)) or abs(de)) / feed
            x, y, z = nx, ny, nz
        elif head == "G92" and "E" in words:
            e = words["E"]
        elif head in ("G90", "G91"):
            abs_xyz = abs_e = head == "G90"
        elif head in ("M82", "M83"):
            abs_e = head == "M82"
        elif head in ("M104", "M109"):
            temp = words.get("S", words.get("R", 0.0))
            nozzle = max(nozzle, temp)
            which = int(words.get("T", tool))
            rise = max(0.0, temp - setpoint.get(which, temp))
            if head == "M109":
                start, climb = heating.pop(which, (clock, 0.0))
                left = max(0.0, climb - rate * (clock - start)) if rate > 0 else climb
                waits[which] = waits.get(which, 0.0) + max(rise, left)
            elif rise > 0:
                heating[which] = (clock, rise)
            setpoint[which] = temp
        elif re.fullmatch(r"T\d+", head):
            if int(head[1:]) != tool:
                changes.append((int(head[1:]), z))
            tool = int(head[1:])
    facts = {"max_nozzle_temp_c": nozzle, "reheat_rise_c": waits, "tool_changes": changes}
    return rows, tuple(sorted(roles, key=roles.__getitem__)), facts


def assert_same(text: str) -> None:
    try:
        rows, roles, expected = oracle(text)
    except SliceError as refused:
        with pytest.raises(SliceError, match=re.escape(str(refused))):
            parse_moves(text)
        return
    moves, facts = parse_moves(text)
    table = np.array(rows, dtype=float).reshape(-1, len(FIELDS))
    for k, name in enumerate(FIELDS):
        got = getattr(moves, name)
        want = table[:, k].astype(got.dtype)
        assert got.tobytes() == want.tobytes(), (name, got, want)  # bit for bit, -0.0 too
    assert moves.roles == roles
    for key, value in expected.items():
        assert repr(facts[key]) == repr(value), key


def test_the_heater_clock_counts_moves_in_place() -> None:
    text = "; heat_rate_c_per_s = 2\nM104 S100 T1\nM104 S200 T1\nM83\nG1 E30 F60\nM109 S200 T1\n"
    assert parse_moves(text)[1]["reheat_rise_c"] == {1: 100 - 2 * 30}


# numbers as slicers write them, and as they may not
PLAIN_NUMBER = st.one_of(
    st.builds(lambda v, d: f"{v:.{d}f}", st.floats(-1000, 1000), st.integers(0, 6)),
    st.integers(-300, 300).map(str),
    st.sampled_from(["-0", "-0.000", ".5", "-.25", "0", "007.50"]),
    st.from_regex(r"-?[0-9]{1,10}\.[0-9]{1,12}", fullmatch=True),  # up to 22 digits
)
ODD_NUMBER = st.sampled_from(["5.", "1e-3", "2.5E2", "+3", "1_0", "abc", "", "1.2.3", "-"])


@st.composite
def move_line(draw: st.DrawFn) -> str:
    letters = draw(st.lists(st.sampled_from("XYZEF"), unique=True, max_size=5))
    if draw(st.integers(0, 2)):  # most lines plain: each letter once, single spaces
        if draw(st.booleans()):
            letters.sort(key="XYZEF".index)  # as slicers order them
        words = [f"{a}{draw(PLAIN_NUMBER)}" for a in letters]
        return " ".join([draw(st.sampled_from(["G1", "G0"])), *words])
    words = [
        f"{draw(st.sampled_from([a, a.lower()]))}{draw(st.one_of(PLAIN_NUMBER, ODD_NUMBER))}"
        for a in letters + draw(st.lists(st.sampled_from("XEFSA"), max_size=2))
    ]
    head = draw(st.sampled_from(["G1", "G0", "g1", "G01", "G1;", "  G1"]))
    sep = draw(st.sampled_from([" ", "  ", "\t"]))
    tail = draw(st.sampled_from(["", " ", " ; note", ";X5", " ;TYPE:no"]))
    return head + "".join(sep + w for w in words) + tail


OTHER_LINE = st.one_of(
    st.sampled_from(
        [
            "G90",
            "G91",
            "M82",
            "M83",
            "g91",
            "G92 X1",
            "T0",
            "T1",
            "",
            "   ",
            "; a comment",
            ";LAYER:3",
            ";TYPE:perimeter",
            ";TYPE:skirt",
            ";TYPE: perimeter ",
            "M104 S0",
            "; heat_rate_c_per_s = 2",
            "G28 ; home",
            "M106 S255",
        ]
    ),  # fmt: skip
    st.builds(lambda v: f"G92 E{v}", PLAIN_NUMBER),
    st.builds(
        lambda head, t, tool: f"{head} S{t}" + ("" if tool is None else f" T{tool}"),
        st.sampled_from(["M104", "M109"]),
        st.integers(0, 300),
        st.one_of(st.none(), st.integers(0, 1)),
    ),
)


@st.composite
def programs(draw: st.DrawFn) -> str:
    lines = draw(st.lists(st.one_of(move_line(), move_line(), OTHER_LINE), max_size=40))
    end = draw(st.sampled_from(["\n", "\r\n"]))
    return end.join(lines) + draw(st.sampled_from(["", end]))


@settings(max_examples=300)
@given(programs())
@example("G91\nG1 X-0\nG1 Y1\nG90\nG1 X-0 E1\nM82\nG1 E-0\n")  # -0: kept relative, + 0 absolute
@example("M82\nG1 E5\nM83\nG1 E1\nG1 E2\nM82\nG1 E4\nG92 E0\nG92 E7\nG1 E8\n")
@example("; heat_rate_c_per_s = 2\nM104 S200 T1\nG1 X10 F600\nT1\nM109 S200 T1\nG1 X0\n")
# a preheat, then 30 s of extruding in place before the wait: 100 - 2 * 30 C left to climb
@example("; heat_rate_c_per_s = 2\nM104 S100 T1\nM104 S200 T1\nM83\nG1 E30 F60\nM109 S200 T1\n")
@example("G1 X1.2.3 Y1\nG1 X2\n")  # a word that is no number is ignored, as firmware does
@example("G1 X1\n; \ud800\nG1 X2\n")  # a lone surrogate (no UTF-8): read line by line
@example("G1 X1\rG1 X2\n")  # a lone carriage return breaks the line too
@example("G1 X1 ; \u00b0C\nG1 X2\u2028G1 X3\n")  # non-ASCII text and a Unicode line break
def test_bulk_reading_matches_line_by_line(text: str) -> None:
    assert_same(text)


def test_plain_lines_are_read_in_bulk() -> None:
    """The scan takes the lines slicers write and leaves every other form to the general path
    (were it to take none, the comparison above would not test it)."""
    from ipmcfab.slicer.analysis import _scan_moves

    lines = ["G1 X1.5 Y-2 E.25", "G0 F3600", "G1", "G1 F60 Y1 X2", "g1 X1", "G1 X1 ;c",
             "G1  X1", "G1 X5.", "G1 X1e3", "G1 X2000000", ";TYPE:x", "G10 X1", "G1 X1 Y2 X3",
             "G1 X-0.000 Z3 F60"]  # fmt: skip
    scan = _scan_moves("\n".join(lines).encode())
    assert scan is not None
    _, _, plain, values = scan
    assert plain.tolist() == [True] * 4 + [False] * 9 + [True]
    assert values[3, [0, 1, 4]].tolist() == [2.0, 1.0, 60.0] and np.isnan(values[3, 2:4]).all()
    assert values[0, [0, 1, 3]].tolist() == [1.5, -2.0, 0.25] and np.isnan(values[0, [2, 4]]).all()
    assert math.copysign(1, values[13, 0]) == -1 and values[13, 2] == 3 and values[13, 4] == 60


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("G1 X1\nG1 X2000000 Y1\n", "line 2: X2000000 is beyond 1e+06"),
        ("G1 X1\n\nG1 Y1e400\n", "line 3: Y1E400 is not a finite number"),
        ("M83\nG1 E-2000000.5\n", "line 2: E-2000000.5 is beyond 1e+06"),
        ("G1 X1\nm104 snan\n", "line 2: SNAN is not a finite number"),
    ],
)
def test_numbers_no_printer_can_follow_are_refused_with_their_line(text: str, message: str) -> None:
    with pytest.raises(SliceError, match=re.escape(message)):
        parse_moves(text)
    assert MAX_WORD == 1e6


@settings(max_examples=100)
@given(st.lists(programs(), min_size=1, max_size=6), st.integers(1, 400))
def test_a_text_scanned_in_pieces_reads_as_one(parts: list[str], chunk: int) -> None:
    """A long program is scanned a piece of whole lines at a time (memory fresh from the
    kernel is slow to fault in): any piece size reads the same as the whole at once."""
    import ipmcfab.slicer.analysis as analysis

    text = "\n".join(p.replace("\r\n", "\n") for p in parts)
    whole = analysis._scan_moves(text.encode())
    old = analysis.SCAN_CHUNK_BYTES
    try:
        analysis.SCAN_CHUNK_BYTES = chunk
        pieces = analysis._scan_in_chunks(text.encode())
    finally:
        analysis.SCAN_CHUNK_BYTES = old
    if whole is None or pieces is None:
        assert whole is None and pieces is None
        return
    for a, b in zip(whole, pieces, strict=True):
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
