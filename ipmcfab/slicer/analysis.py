"""G-code analysis (``ipmcfab gcode-info``): what a program does, read from the file alone.

Understands G0/G1 (absolute or relative XYZ, M82/M83 extrusion, G92), the heater commands
M104/M109/M140/M190, and ``;TYPE:`` comments (written by ipmcfab, PrusaSlicer and Cura) to
tell prime lines and skirts from the part. Works on any slicer's output.
"""

from __future__ import annotations

import contextlib
import math
import re
from collections import Counter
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
    """
    rows: list[tuple[float, ...]] = []
    facts: dict[str, Any] = {"max_nozzle_temp_c": 0.0, "max_bed_temp_c": 0.0}
    left_out: dict[str, str] = {}
    roles: dict[str, int] = {"": 0}
    role = 0
    x = y = z = e = 0.0
    feed = 0.0
    abs_xyz, abs_e = True, True
    tool = 0
    setpoint: dict[int, float] = {}
    standby: dict[int, float] = {}
    waits: dict[int, float] = {}
    hottest: dict[int, float] = {}
    heating: dict[int, tuple[float, float]] = {}  # tool -> (clock at the M104 up, degrees)
    clock = 0.0  # seconds of moves so far, as analyze_gcode counts them
    changes: list[tuple[int, float]] = []  # (tool selected, z at the change)
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line[0] == ";":
            if line.startswith(";TYPE:"):
                role = roles.setdefault(line[6:].strip(), len(roles))
            else:
                m = _HEADER.match(line)
                if m:
                    key = "density_g_cm3" if "density" in m.group(1) else "filament_diameter_mm"
                    with contextlib.suppress(ValueError):  # "1.2.3": not a number, ignored
                        facts.setdefault(key, float(m.group(2)))
                m = _LEFT_OUT.match(line)
                if m:
                    left_out.setdefault(m.group(1), m.group(2).strip())
                m = _TOOL_HEADER.match(line)
                if m:
                    facts.setdefault(m.group(1), m.group(2))
            continue
        code = line.split(";", 1)[0].upper()
        head = code.split(None, 1)[0] if code else ""
        if head in ("G0", "G1"):
            words = _words(code[len(head) :], number)
            nx = words["X"] + (0 if abs_xyz else x) if "X" in words else x
            ny = words["Y"] + (0 if abs_xyz else y) if "Y" in words else y
            nz = words["Z"] + (0 if abs_xyz else z) if "Z" in words else z
            de = 0.0
            if "E" in words:
                value = words["E"]
                de = value - e if abs_e else value
                e = value if abs_e else e + value
            if "F" in words:
                feed = words["F"] / 60.0
            rows.append((x, y, z, nx, ny, nz, de, feed, role, tool))
            if feed > 0:
                step = math.dist((x, y, z), (nx, ny, nz)) or abs(de)
                clock += step / feed
            x, y, z = nx, ny, nz
        elif head == "G92":
            words = _words(code[3:], number)
            if "E" in words:
                e = words["E"]
        elif head == "G90":
            abs_xyz, abs_e = True, True
        elif head == "G91":
            abs_xyz, abs_e = False, False
        elif head == "M82":
            abs_e = True
        elif head == "M83":
            abs_e = False
        elif head in ("M104", "M109", "M140", "M190"):
            words = _words(code[len(head) :], number)
            temp = words.get("S", words.get("R", 0.0))
            key = "max_bed_temp_c" if head in ("M140", "M190") else "max_nozzle_temp_c"
            facts[key] = max(facts[key], temp)
            if head in ("M104", "M109"):
                which = int(words.get("T", tool))
                rate = _rate(facts)
                rise = max(0.0, temp - setpoint.get(which, temp))
                if head == "M109":
                    # degrees still to climb: a preheat (an M104 up, earlier) has had time
                    start, climb = heating.pop(which, (clock, 0.0))
                    left = max(0.0, climb - rate * (clock - start)) if rate > 0 else climb
                    waits[which] = waits.get(which, 0.0) + max(rise, left)
                elif rise > 0:
                    heating[which] = (clock, rise)
                elif "T" in words and 0 < temp < hottest.get(which, 0.0):
                    standby[which] = min(standby.get(which, temp), temp)
                setpoint[which] = temp
                hottest[which] = max(hottest.get(which, 0.0), temp)
        elif _TOOL.match(head):
            new = int(head[1:])
            if new != tool:
                changes.append((new, z))
            tool = new
    arr = np.array(rows, dtype=float).reshape(-1, 10)
    moves = Moves(
        x0=arr[:, 0],
        y0=arr[:, 1],
        z0=arr[:, 2],
        x1=arr[:, 3],
        y1=arr[:, 4],
        z1=arr[:, 5],
        de=arr[:, 6],
        feed_mm_s=arr[:, 7],
        role=arr[:, 8].astype(np.int64),
        roles=tuple(sorted(roles, key=roles.__getitem__)),
        tool=arr[:, 9].astype(np.int64),
    )
    facts["tool_changes"] = changes
    facts["standby"] = standby
    facts["reheat_rise_c"] = waits
    facts["tool_max_c"] = hottest
    if left_out:
        facts["left_out"] = _left_out(left_out)
    return moves, facts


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
    reached = np.column_stack([moves.x1, moves.y1, moves.z1])
    lo, hi = reached.min(axis=0), reached.max(axis=0)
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
