"""The whole timeline from the first print to a plated, segmented part.

Prints run one after another on the one printer (time from the slicer's G-code analysis plus a
fixed set-up allowance); then every printed piece goes through the wet protocol together (the
process module plans a robot's pieces in one set of baths), whose steps are grouped here into
hydrolysis, acid exchange, each plating cycle and segmentation, with their own durations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ipmcfab.process.protocol import Protocol
from ipmcfab.workflow.results import PartBuild, Timeline, TimelineRow

__all__ = ["PRINT_SETUP_MIN", "PRINT_HANDS_ON_MIN", "print_rows", "wet_rows", "build_timeline"]

#: Minutes added to each print for heating and removal. assumption: the bed must reach 200 C
#: and the nozzle 300 C before the first move (the G-code waits, M190/M109, but its time
#: estimate counts moves only) and the part cools before it comes off; the printer file gives
#: no heating rates, so 20 min is a round allowance, not a measurement.
PRINT_SETUP_MIN = 20.0
#: Attended minutes per print. assumption: load the file and filament, watch the first layer,
#: take the part off (the rest of a print is unattended).
PRINT_HANDS_ON_MIN = 10.0

_WET_LABELS = {
    "hydrolysis": "Functionalize (hydrolysis), rinse and check",
    "plating": "Acid exchange and rinse",
    "segmentation": "Segment the electrodes",
}


def print_rows(parts: Sequence[PartBuild]) -> list[TimelineRow]:
    """One row per printed copy, back to back from minute 0, copies of one file together."""
    rows: list[TimelineRow] = []
    clock = 0.0
    for part in parts:
        moves_min = part.gcode_info.estimated_time_s / 60.0
        # A two-tool print also waits for each tool to reheat after its standby (an upper
        # bound, from gcode-info); a one-tool print has no such waits.
        tools = part.gcode_info.tools or ()  # None on a one-tool print
        reheat_min = sum(t.reheat_wait_s for t in tools if math.isfinite(t.reheat_wait_s)) / 60
        for k, role in enumerate(part.roles):
            duration = moves_min + reheat_min + PRINT_SETUP_MIN
            copy = f" ({k + 1} of {part.copies})" if part.copies > 1 else ""
            rows.append(
                TimelineRow(
                    label=f"Print {part.name}{copy}: {role}",
                    stage="print",
                    start_min=clock,
                    duration_min=duration,
                    hands_on_min=PRINT_HANDS_ON_MIN,
                    detail=f"`{part.files['gcode']}`: {moves_min:.1f} min of moves "
                    + (f"+ {reheat_min:.1f} min tool reheats " if tools else "")
                    + f"+ {PRINT_SETUP_MIN:g} min heat-up and removal",
                )
            )
            clock += duration
    return rows


def _group(title: str, stage: str) -> tuple[str, str]:
    if stage == "plating" and title.startswith("Cycle "):
        cycle = title.split(":", 1)[0].removeprefix("Cycle ")
        return stage, f"Plating cycle {cycle}: Pt salt soak, NaBH4 reduction, rinse"
    if stage == "plating" and title.startswith("Optional"):
        return stage, "Optional electroless developing"
    return stage, _WET_LABELS.get(stage, stage.capitalize())


def wet_rows(protocol: Protocol, start_min: float) -> list[TimelineRow]:
    """The protocol's steps grouped into timeline rows, starting at ``start_min``.

    Consecutive steps of one stage (and one plating cycle) make one row; its duration and
    hands-on time are the sums of its steps' and its detail names the step numbers.
    """
    rows: list[TimelineRow] = []
    groups: list[tuple[tuple[str, str], list[int]]] = []
    for i, step in enumerate(protocol.steps):
        key = _group(step.title, step.stage)
        if groups and groups[-1][0] == key:
            groups[-1][1].append(i)
        else:
            groups.append((key, [i]))
    for (stage, label), indices in groups:
        steps = [protocol.steps[i] for i in indices]
        first, last = steps[0].number, steps[-1].number
        numbers = f"steps {first}-{last}" if last > first else f"step {first}"
        temps = sorted({s.temperature_c for s in steps if s.temperature_c is not None})
        warm = f" at {', '.join(f'{t:g}' for t in temps)} C" if temps else ""
        rows.append(
            TimelineRow(
                label=label,
                stage=stage,
                start_min=start_min + steps[0].start_min,
                duration_min=float(sum(s.duration_min for s in steps)),
                hands_on_min=float(sum(s.hands_on_min for s in steps)),
                detail=f"protocol {numbers}{warm}",
            )
        )
    return rows


def build_timeline(parts: Sequence[PartBuild], protocol: Protocol) -> Timeline:
    """Prints of every copy, then the wet protocol of all pieces together."""
    prints = print_rows(parts)
    start = prints[-1].end_min if prints else 0.0
    return Timeline(rows=tuple(prints + wet_rows(protocol, start)))
