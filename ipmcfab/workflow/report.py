"""The build report as document blocks: what to print, in what order, the timeline, the gait.

:func:`report_blocks` lays out one :class:`~ipmcfab.workflow.results.BuildResult`; the same blocks
become ``report.md`` (images linked) and ``index.html`` (images embedded). Every number shown is
read from a stage's own result (G-code analysis, the process plan, the estimate, the
optimisation run).
"""

from __future__ import annotations

from pathlib import Path

from ipmcfab.estimate import ParameterRow
from ipmcfab.learning.waveforms import column_name
from ipmcfab.process.protocol import Protocol
from ipmcfab.workflow.document import Block, Bullets, Heading, Image, Paragraph, Table
from ipmcfab.workflow.results import BuildResult, CalibrationRecord, GaitBuild, RobotBuild
from ipmcfab.workflow.robot import paired_rows
from ipmcfab.workflow.summary import hours_text, summary_document
from ipmcfab.workflow.timeline import PRINT_HANDS_ON_MIN, PRINT_SETUP_MIN

__all__ = ["report_blocks", "summary_document", "FILE_DESCRIPTIONS"]

#: What each file role is, for the file table.
FILE_DESCRIPTIONS = {
    "stl": "mesh to print (mm)",
    "regions_ply": "mesh coloured by electrode region",
    "regions_json": "electrode regions: faces, areas, pairs, polarity",
    "gcode": "G-code, XR-resin profile",
    "preview": "toolpath preview (four layers, first to last)",
    "gcode_info": "G-code summary (`ipmcfab gcode-info --json`)",
    "protocol_md": "wet protocol of this part alone, for the bench",
    "protocol_json": "the same protocol, every number, for programs",
    "assembly": "assembly: every module placed on the tube",
    "parameters_json": "actuator parameters, estimated and measured",
    "parameters_txt": "the same, as `ipmcfab estimate` prints it",
    "trajectory": "simulated positions under the proposed gait",
    "convergence": "speed per evaluation of the gait optimisation",
    "waveforms": "drive voltage of every actuator, one row per sample (+ extends / opens)",
    "gait_json": "the proposed gait and every evaluation",
    "materials_3mf": "the part in two materials (part and mask), one object each (--mask-material)",
}

_ROBOT_PROTOCOL = {
    "protocol_md": "wet protocol of every piece in one set of baths (the plan the timeline uses)",
    "protocol_json": "the same robot protocol, every number, for programs",
}


def _link(path: str) -> str:
    return f"[`{path.rsplit('/', 1)[-1]}`]({path})"


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _overview(result: BuildResult) -> list[Block]:
    t = result.timeline
    pieces = sum(p.copies for p in result.parts)
    what = ", ".join(f"{p.copies} x {p.name}" for p in result.parts)
    if result.robot is not None:
        r = result.robot
        intro = (
            f"Robot **{r.name}**, chain `{r.chain}` (L = gripper leg, B = linear-actuator body, "
            f"rear to front), built from `{result.input}`."
        )
    else:
        intro = f"Part **{result.name}**, built from `{result.input}`."
    rows = [
        ("Pieces to print", f"{pieces} ({what})"),
        ("Printing, all pieces", hours_text(t.stage_min("print"))),
        (
            "Wet work (hydrolysis, plating, segmentation)",
            hours_text(t.total_min - t.stage_min("print")),
        ),
        (
            "First print to plated, segmented " + result.kind,
            f"**{hours_text(t.total_min)}** ({t.total_min / 1440:.1f} days)",
        ),
        ("Hands-on time", hours_text(t.hands_on_min)),
    ]
    if result.robot is not None:
        g = result.robot.gait
        rows.append(("Proposed gait (model)", f"{_gait_text(g)}: **{g.speed_cm_min:.2f} cm/min**"))
    if result.calibration is not None:
        c = result.calibration
        rows.append(("Calibration", f"`{c.path}` (sha256 `{c.sha256[:16]}`)"))
    return [
        Heading(f"ipmcfab build: {result.name}", 1),
        Paragraph(intro),
        Table(("At a glance", ""), tuple(rows)),
        Paragraph(
            f"Material XR resin (Nafion precursor) on the `ipmc-printer`, chemistry recipe "
            f"`carrico2019`; seed {result.seed}. Every number below comes from the stage that "
            "computes it (slicer, process, estimate, dynamics, learning); `build.json` holds "
            "them all for programs.",
            note=True,
        ),
    ]


def _print_section(result: BuildResult, folder: Path) -> list[Block]:
    rows = []
    queue = [row for row in result.timeline.rows if row.stage == "print"]
    k = 0
    for part in result.parts:
        info = part.gcode_info
        mass = _fmt(info.filament_g, ".2f")
        for _ in part.roles:
            row = queue[k]
            k += 1
            rows.append(
                (
                    str(k),
                    row.label.removeprefix("Print "),
                    _link(part.files["gcode"]),
                    str(info.layers),
                    mass,
                    hours_text(info.estimated_time_s / 60.0),
                    f"+{hours_text(row.start_min)}",
                )
            )
    blocks: list[Block] = [
        Heading("What to print, in what order"),
        Paragraph(
            "Print the pieces one after another on the printer, in this order (copies of one "
            "G-code file back to back). All of them then go through the wet work together, so "
            "the order does not change the total time."
        ),
        Table(
            ("#", "piece", "G-code", "layers", "filament (g)", "print time", "starts at"),
            tuple(rows),
            numeric=(0, 3, 4, 5, 6),
            caption=f"Print time is the G-code's own estimate (moves at their feed rate); the "
            f"timeline adds {PRINT_SETUP_MIN:g} min per print for heat-up and removal.",
        ),
    ]
    for part in result.parts:
        info = part.gcode_info
        blocks += [
            Heading(f"{part.name}", 3),
            Paragraph(
                f"{part.kind.replace('_', ' ')}, {part.volume_mm3:.1f} mm³, plated area "
                f"{part.plated_area_mm2:.1f} mm²; {info.layers} layers, filament "
                f"{info.filament_mm:.0f} mm ({info.filament_mm3:.1f} mm³), nozzle "
                f"{info.max_nozzle_temp_c:g} C, bed {info.max_bed_temp_c:g} C, peak flow "
                f"{info.max_volumetric_flow_mm3_s:.2f} mm³/s. Files: "
                + ", ".join(_link(part.files[r]) for r in ("gcode", "stl", "regions_ply"))
                + "."
            ),
            Image(
                part.files["preview"],
                (folder / part.files["preview"]).read_bytes(),
                f"Toolpaths of {part.name}: four layers from the first to the last.",
            ),
        ]
    return blocks


def _timeline_section(result: BuildResult) -> list[Block]:
    t = result.timeline
    rows = [
        (
            str(i + 1),
            row.label,
            f"+{hours_text(row.start_min)}",
            hours_text(row.duration_min),
            hours_text(row.hands_on_min),
            row.detail,
        )
        for i, row in enumerate(t.rows)
    ]
    rows.append(("", "Total", "", hours_text(t.total_min), hours_text(t.hands_on_min), ""))
    wet = result.robot.files if result.robot else result.parts[0].files
    return [
        Heading("Timeline: from print to plated part"),
        Paragraph(
            f"Everything from the first print to a plated, segmented {result.kind}, start "
            f"times from the start of the first print. Step by step, with reagents, amounts, "
            f"checks and safety notes: {_link(wet['protocol_md'])}."
        ),
        Table(
            ("#", "step", "starts at", "takes", "hands-on", "detail"),
            tuple(rows),
            numeric=(0, 2, 3, 4),
            emphasise_last=True,
            caption=f"Hands-on time of a print is an allowance of {PRINT_HANDS_ON_MIN:g} min "
            "(file, filament, first layer, removal); the wet steps' come from the recipe.",
        ),
    ]


def _wet_section(result: BuildResult) -> list[Block]:
    protocol = result.robot.protocol if result.robot else result.parts[0].protocol
    h, bath, pt = protocol.hydrolysis, protocol.bath, protocol.plating
    rows = tuple(
        (
            p.name,
            str(p.copies),
            f"{p.protocol.hydrolysis.depth_um:.0f}",
            hours_text(p.protocol.hydrolysis.total_min),
            hours_text(p.protocol.total_min),
            _link(p.files["protocol_md"]),
        )
        for p in result.parts
    )
    blocks: list[Block] = [
        Heading("Wet work: hydrolysis, plating, segmentation"),
        Paragraph(
            f"Hydrolysis at {h.temperature_c:g} C to a depth of **{h.depth_um:.0f} µm** (the "
            f"deepest interior point, from the mesh): {h.reaction_min:.0f} min + "
            f"{h.dwell_min:g} min dwell = **{hours_text(h.total_min)}**. Bath "
            f"{bath.volume_ml:.0f} mL: {bath.koh_pellets_g:.1f} g KOH pellets, "
            f"{bath.dmso_ml:.1f} mL DMSO, {bath.water_ml:.1f} mL water. Plating: "
            f"{pt.cycles} cycles, each {pt.salt_g_per_cycle:.2f} g of Pt salt in "
            f"{pt.bath_ml:.0f} mL ({pt.salt_g_per_l:.1f} g/L) for "
            f"{pt.plated_area_mm2:.0f} mm² of electrode."
        ),
        Table(
            ("part", "copies", "depth (µm)", "hydrolysis", "wet work alone", "protocol"),
            rows,
            numeric=(1, 2, 3, 4),
            caption="Each part's own protocol, for making it alone; a robot's pieces share the "
            "baths of the robot protocol above (its hydrolysis time is set by the deepest part).",
        ),
    ]
    if protocol.warnings:
        blocks += [Paragraph("**Read before starting:**"), Bullets(tuple(protocol.warnings))]
    blocks += _wiring_blocks(protocol, waveforms=result.robot is not None)
    return blocks


def _wiring_blocks(protocol: Protocol, waveforms: bool) -> list[Block]:
    """Which electrodes go to + of each drive: the protocol's wiring, by waveform column
    (``waveforms``: the build wrote a waveforms.csv, a robot's)."""
    if not protocol.wiring:
        return []
    drives: dict[str, tuple[list[str], list[str], str]] = {}
    for w in protocol.wiring:
        plus, minus, module = drives.setdefault(w.drive or w.module, ([], [], w.module))
        plus.append(w.exterior if w.forward_anode == "exterior" else w.interior)
        minus.append(w.interior if w.forward_anode == "exterior" else w.exterior)
    rows = tuple(
        (column_name(drive) if waveforms else drive, module, ", ".join(plus), ", ".join(minus))
        for drive, (plus, minus, module) in drives.items()
    )
    return [
        Table(
            (
                "drive (waveforms.csv column)" if waveforms else "drive",
                "module",
                "+ when positive",
                "-",
            ),
            rows,
            caption="Wiring of every pair, from the part's mechanics (the same polarity the "
            "estimate's alpha and the protocol use): a positive voltage extends a body and "
            "opens a leg.",
        )
    ]


#: The parameter table's figures: (ParameterRow field, format), in column order.
_PARAMETER_COLUMNS = (
    ("resistance_ohm", ".0f"),
    ("capacitance_mf", ".1f"),
    ("tau_s", ".2f"),
    ("m1_g", ".2f"),
    ("m2_g", ".2f"),
    ("b_dyn_s_per_cm", ".0f"),
    ("c_dyn_s_per_cm", ".0f"),
    ("k_n_per_cm", ".2f"),
    ("alpha_n_per_c", ".3g"),
)


def _parameter_row(label: str, source: str, row: ParameterRow) -> tuple[str, ...]:
    return (label, source, *(_fmt(getattr(row, k), f) for k, f in _PARAMETER_COLUMNS))


def _band_row(row: ParameterRow) -> tuple[str, ...] | None:
    """The 5-95 % line under an estimated row ('' where a figure has no band)."""
    if row.band is None:
        return None
    cells = []
    for key, spec in _PARAMETER_COLUMNS:
        band = row.band.get(key)
        cells.append("" if band is None else f"{band[0]:{spec}}-{band[1]:{spec}}")
    return ("", "5-95 %", *cells)


def _parameter_section(robot: RobotBuild, calibration: CalibrationRecord | None) -> list[Block]:
    rows = []
    for est, meas in paired_rows(robot.rows):
        rows.append(_parameter_row(est.label, "estimate from geometry", est))
        band = _band_row(est)
        if band is not None:
            rows.append(band)
        if meas is not None:
            rows.append(_parameter_row("", f"measured: Table 1, {meas.label}", meas))
    constants = (
        "the material's own constants, each band from their documented ranges"
        if calibration is None
        else f"the calibration `{calibration.path}` (sha256 `{calibration.sha256[:16]}`; "
        f"{calibration.provenance}), each band from its covariance"
    )
    return [
        Heading("Actuator parameters"),
        Paragraph(
            "Each actuator estimated from the printed geometry, with its 5-95 % band, beside "
            "the paper's measured actuator (Table 1) it stands for, in Table 1's units. "
            f"Estimated with {constants}. The gait below uses "
            f"**{robot.gait.parameters}** parameters. Files: "
            f"{_link(robot.files['parameters_txt'])}, {_link(robot.files['parameters_json'])}."
        ),
        Table(
            (
                "actuator",
                "source",
                "R (ohm)",
                "C (mF)",
                "tau (s)",
                "m1 (g)",
                "m2 (g)",
                "b (dyn s/cm)",
                "c (dyn s/cm)",
                "k (N/cm)",
                "alpha (N/C)",
            ),
            tuple(rows),
            numeric=tuple(range(2, 11)),
            caption="'-' where Table 1 gives no value or the quantity does not apply (a leg "
            "has no m2, b, k or alpha; Table 1 gives no alpha).",
        ),
    ]


def _gait_text(gait: GaitBuild) -> str:
    return ", ".join(f"{n} {p:.0f}" for n, p in zip(gait.actuators, gait.phases_deg, strict=True))


def _gait_section(robot: RobotBuild, folder: Path) -> list[Block]:
    g = robot.gait
    rows = [("proposed (BO)", *(f"{p:.0f}" for p in g.phases_deg), f"{g.speed_cm_min:.2f}")]
    if g.paper_phases_deg is not None and g.paper_speed_cm_min is not None:
        rows.append(
            (
                "paper, Table 2",
                *(f"{p:.0f}" for p in g.paper_phases_deg),
                f"{g.paper_speed_cm_min:.2f}",
            )
        )
    n = len(g.actuators)
    comparison = ""
    if g.paper_speed_cm_min is not None and g.paper_speed_cm_min > 0:
        ratio = g.speed_cm_min / g.paper_speed_cm_min
        more = (
            f"; `ipmcfab optimize {robot.name} --evals {2 * g.evaluations}` searches longer"
            if ratio < 0.97
            else ""
        )
        comparison = (
            f" The paper's optimised gait (Table 2) gives {g.paper_speed_cm_min:.2f} cm/min on "
            f"the same model; this run reaches {ratio:.0%} of that{more}."
        )
    return [
        Heading("Proposed gait"),
        Paragraph(
            f"Bayesian optimisation (the paper's Alg. 1, with the learning package's default "
            f"acquisition and target) of the phases on the dynamics model, {g.evaluations} "
            f"evaluations, seed {g.seed}: each a "
            f"{g.duration_s:g} s run from rest at {g.amplitude_v:g} V, {g.frequency_hz:g} Hz; "
            f"body 1 is the 0 deg reference.{comparison}"
        ),
        Table(
            ("gait", *(f"{a} (deg)" for a in g.actuators), "speed (cm/min)"),
            tuple(rows),
            numeric=tuple(range(1, n + 2)),
        ),
        *([Paragraph(f"Does it crawl at all on the tube? {g.grip}")] if g.grip else []),
        Paragraph(
            f"Drive: actuator j gets V = {g.amplitude_v:g} sin(2 pi {g.frequency_hz:g} t + "
            f"phase_j) volts; {_link(g.files['waveforms'])} samples it at "
            f"{g.sample_rate_hz:g} Hz for {g.duration_s:g} s (columns in the order above). "
            f"Every evaluation: {_link(g.files['gait_json'])}."
        ),
        Image(
            g.files["trajectory"],
            (folder / g.files["trajectory"]).read_bytes(),
            "Simulated rear, central and front positions under the proposed gait (like Fig. 8).",
            62,
        ),
        Image(
            g.files["convergence"],
            (folder / g.files["convergence"]).read_bytes(),
            "Speed of each evaluated gait and of the recommendation after each evaluation.",
            58,
        ),
    ]


def _files_section(result: BuildResult) -> list[Block]:
    rows: list[tuple[str, str, str]] = []
    for part in result.parts:
        rows += [
            (part.name, _link(path), FILE_DESCRIPTIONS[role]) for role, path in part.files.items()
        ]
    if result.robot is not None:
        r = result.robot
        for role, path in {**r.files, **r.gait.files}.items():
            text = _ROBOT_PROTOCOL.get(role, FILE_DESCRIPTIONS[role])
            rows.append((r.name, _link(path), text))
    rows += [
        ("build", _link("build.json"), "every number of this report, for programs"),
        ("build", _link("report.md"), "this report, Markdown"),
        ("build", _link("index.html"), "this report, one self-contained HTML page"),
    ]
    return [Heading("Files"), Table(("for", "file", "what it is"), tuple(rows))]


def _limits_section(result: BuildResult) -> list[Block]:
    items = [
        "Print times are the G-code's move times at their feed rates (no acceleration) plus "
        f"an assumed {PRINT_SETUP_MIN:g} min per print for heating and removal.",
        "The wet steps follow one another without gaps (no nights or weekends); the "
        "hydrolysis bath could be made up during the last print.",
        "Hydrolysis time follows the recipe's rate model and the depth of the deepest point; "
        "check the conversion by staining before plating, as the protocol says.",
    ]
    if result.robot is not None:
        items += [
            "The gait is optimised on the dynamics model (a viscous film at the legs, bounded "
            "by mu x (weight share + grip force), no stiction); on the real robot the paper "
            "measured about 75 % of the simulated speed. Refine it on the robot with "
            "`ipmcfab campaign`. Whether the design crawls at all (its legs' Coulomb balance) "
            f"is the last line of `ipmcfab simulate {result.name} --phases ...`.",
            "Estimated parameters come from geometry and material constants; the measured "
            "Table 1 values are the paper's actuators, not yours: identify your own with "
            "`ipmcfab identify`.",
        ]
    return [Heading("Assumptions and limits"), Bullets(tuple(items))]


def report_blocks(result: BuildResult, folder: Path) -> list[Block]:
    """The report of ``result``; images are read from the build folder ``folder``."""
    blocks = _overview(result)
    blocks += _print_section(result, folder)
    blocks += _timeline_section(result)
    blocks += _wet_section(result)
    if result.robot is not None:
        blocks += _parameter_section(result.robot, result.calibration)
        blocks += _gait_section(result.robot, folder)
    blocks += _files_section(result)
    blocks += _limits_section(result)
    return blocks
