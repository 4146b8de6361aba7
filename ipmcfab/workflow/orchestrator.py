"""``ipmcfab build``: every stage for a part or a robot, into one folder, with a report.

The folder is built in a temporary directory beside the destination and renamed into place
(:func:`ipmcfab.io.atomic_directory`): a bad input, or any failure in a stage, leaves no
half-written folder and an earlier build untouched. The same input and seed give the same
files: every stage is deterministic (the optimiser is seeded) and no file carries a date.
"""

from __future__ import annotations

import json
from pathlib import Path

from ipmcfab import __version__
from ipmcfab.errors import SpecError
from ipmcfab.geometry import MESH_SUFFIXES, Assembly, Part, load_input
from ipmcfab.io import atomic_directory, check_output_folder
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.resources import find_preset
from ipmcfab.slicer import SliceSettings
from ipmcfab.slicer.mask import DEFAULT_MASK_MODE, resolve_mask_mode
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer
from ipmcfab.workflow.document import to_html, to_markdown
from ipmcfab.workflow.parts import (
    Stock,
    distinct_parts,
    geometry_stage,
    json_text,
    masked_slice_stage,
    protocol_stage,
    slice_stage,
    write_file,
)
from ipmcfab.workflow.report import report_blocks, summary_document
from ipmcfab.workflow.results import BuildResult, CalibrationRecord, PartBuild, RobotBuild
from ipmcfab.workflow.robot import (
    DEFAULT_EVALUATIONS,
    ROBOT_FOLDER,
    assembly_stage,
    gait_stage,
    parameter_stage,
)
from ipmcfab.workflow.timeline import build_timeline

__all__ = [
    "DEFAULT_INPUT",
    "MATERIAL",
    "PRINTER",
    "RECIPE",
    "MARKER",
    "build",
    "stage_names",
]

#: What ``ipmcfab build`` builds without an argument: the paper's LBBL crawler (Fig. 3a2).
DEFAULT_INPUT = "crawler-lbbl"
#: The paper's material, printer and chemistry (Methods).
MATERIAL, PRINTER, RECIPE = "xr-resin", "ipmc-printer", "carrico2019"
#: ``build.json``'s ``generator``: marks a folder this command may replace.
MARKER = "ipmcfab build"


def _written_by_build(out: Path) -> bool:
    """True when every file in ``out`` is one a build wrote (listed in its ``build.json``)."""
    try:
        summary = json.loads((out / "build.json").read_text(encoding="utf-8"))
        listed = set(summary["files"]) if summary.get("generator") == MARKER else None
    except (OSError, ValueError, AttributeError, KeyError, TypeError):
        listed = None
    if listed is None:
        return False
    present = {str(p.relative_to(out)) for p in out.rglob("*") if not p.is_dir()}
    return present <= listed


def _check_destination(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise SpecError(f"out_dir {out}: is a file; give a folder for the build", field="out_dir")
    check_output_folder(out)
    if out.is_dir() and any(out.iterdir()) and not _written_by_build(out):
        raise SpecError(
            f"out_dir {out}: the folder exists and holds files that no ipmcfab build wrote "
            "(build.json lists what a build wrote): choose a new folder, or move those files out",
            field="out_dir",
        )


def _resolve(source: str | Path) -> tuple[str, Path | None]:
    """The input as given and, for a spec or preset, the spec file it names."""
    text = str(source)
    if Path(text).suffix.lower() in MESH_SUFFIXES:
        if not Path(text).is_file():
            raise SpecError(f"{text}: no such mesh file")
        return text, None
    return text, find_preset(text)


def _calibration_record(calibration: str | Path | None) -> CalibrationRecord | None:
    """Read (and so check) the calibration before anything is built; None without one."""
    if calibration is None:
        return None
    import hashlib

    from ipmcfab.estimate.calibration_file import load_calibration

    loaded = load_calibration(calibration)
    digest = hashlib.sha256(Path(calibration).read_bytes()).hexdigest()
    return CalibrationRecord(str(calibration), digest, loaded.provenance)


def stage_names(loaded_parts: list[str], robot: bool) -> list[str]:
    """Progress labels of the stages, in order, for parts named ``loaded_parts``."""
    names = ["geometry"]
    for name in loaded_parts:
        names += [f"slice {name}", f"protocol {name}"]
    if robot:
        names += ["protocol robot", "parameters", "gait (Bayesian optimisation)"]
    return [*names, "report"]


def _stage(progress: ProgressCallback | None, label: str) -> ProgressCallback:
    """Forward a stage's inner progress under the stage's own label."""

    def forward(done: int, total: int, inner: str) -> None:
        report(progress, done, total, f"{label}: {inner}" if inner else label)

    return forward


def _part_build(
    part: Part,
    roles: tuple[str, ...],
    files: dict[str, str],
    stock: Stock,
    tmp: Path,
    progress: ProgressCallback | None,
) -> PartBuild:
    """Slice one distinct part and plan its own protocol; ``files`` are its geometry files."""
    mask_plan = None
    if stock.mask is None:
        sliced, info = slice_stage(
            part,
            stock.material,
            stock.printer,
            stock.settings,
            tmp,
            _stage(progress, f"slice {part.name}"),
        )
    else:
        sliced, info, mask_plan = masked_slice_stage(
            part, stock, tmp, _stage(progress, f"slice {part.name}")
        )
    wet, protocol = protocol_stage(
        part,
        stock.material,
        stock.recipe,
        stock.printer,
        info.filament_mm3,
        tmp,
        f"parts/{part.name}",
        _stage(progress, f"protocol {part.name}"),
        None if mask_plan is None else {part.name: mask_plan},
    )
    return PartBuild(
        name=part.name,
        kind=part.kind,
        copies=len(roles),
        roles=roles,
        files={**files, **sliced, **wet},
        gcode_info=info,
        protocol=protocol,
        volume_mm3=part.volume_mm3,
        plated_area_mm2=part.plated_area_mm2,
        mask_plan=mask_plan,
    )


def _robot_build(
    robot: Assembly,
    spec_path: Path,
    parts: list[PartBuild],
    assembly_files: dict[str, str],
    stock: Stock,
    tmp: Path,
    seed: int,
    evaluations: int,
    progress: ProgressCallback | None,
    calibration: Path | None = None,
) -> RobotBuild:
    """The robot's batch protocol, actuator table and gait (``calibration``: estimate the
    parts with it)."""
    all_mm3 = sum(p.gcode_info.filament_mm3 * p.copies for p in parts)
    wet, batch = protocol_stage(
        robot,
        stock.material,
        stock.recipe,
        stock.printer,
        all_mm3,
        tmp,
        ROBOT_FOLDER,
        _stage(progress, "protocol robot"),
        {p.name: p.mask_plan for p in parts if p.mask_plan is not None} or None,
    )
    report(progress, 0, 1, "parameters")
    rows, table_files = parameter_stage(robot, spec_path, tmp, calibration)
    report(progress, 1, 1, "parameters")
    gait = gait_stage(
        robot,
        spec_path,
        tmp,
        seed,
        evaluations,
        _stage(progress, "gait (Bayesian optimisation)"),
        calibration,
    )
    return RobotBuild(
        name=robot.name,
        chain=robot.spec.chain,
        modules=tuple(letter for letter, _, _ in robot.modules),
        rows=rows,
        protocol=batch,
        gait=gait,
        files={**assembly_files, **table_files, **wet},
    )


def build(
    input: str | Path | None = None,
    out_dir: str | Path = "build",
    seed: int = 0,
    progress: ProgressCallback | None = None,
    *,
    evaluations: int = DEFAULT_EVALUATIONS,
    calibration: str | Path | None = None,
    mask_material: str | None = None,
    mask_mode: str | None = None,
) -> BuildResult:
    """Build everything a lab needs for ``input`` into ``out_dir``.

    input : a robot or shape preset name, a spec file (.toml) or a mesh (STL/OBJ/PLY/3MF);
    default the paper's LBBL crawler. seed : seeds the gait optimisation. evaluations : its
    budget of model evaluations. progress : called as ``(done, total, "stage: detail")``.
    calibration : a file of ``ipmcfab calibrate``: the robot's parameters (table and gait)
    are estimated with it, and the report and ``build.json`` record its path and SHA-256.
    mask_material : print every part's electrode gaps in this mask material (tool T1) in
    ``mask_mode`` ("through-wall", the default, or "skin"); the protocol then cuts none of them.
    Returns the :class:`BuildResult`. Raises the stages' one-line errors; then nothing is
    written and an existing ``out_dir`` is left as it was.
    """
    text, spec_path = _resolve(DEFAULT_INPUT if input is None else input)
    out = Path(out_dir)
    _check_destination(out)
    record = _calibration_record(calibration)
    loaded = load_input(text if spec_path is None else spec_path)
    stock = Stock(
        load_material(MATERIAL),
        load_printer(PRINTER),
        load_chemistry_recipe(RECIPE),
        SliceSettings(),
        None if mask_material is None else load_mask_material(mask_material),
        resolve_mask_mode(mask_mode, mask_material) or DEFAULT_MASK_MODE,
    )
    pieces = distinct_parts(loaded)
    labels = stage_names([p.name for p, _ in pieces], isinstance(loaded, Assembly))
    with atomic_directory(out, owned=_written_by_build) as tmp:
        report(progress, 0, 1, labels[0])
        geometry = [geometry_stage(part, tmp) for part, _ in pieces]
        assembly_files = assembly_stage(loaded, tmp) if isinstance(loaded, Assembly) else {}
        report(progress, 1, 1, labels[0])
        parts = [
            _part_build(part, roles, files, stock, tmp, progress)
            for (part, roles), files in zip(pieces, geometry, strict=True)
        ]
        if stock.mask is not None and isinstance(loaded, Assembly):  # the 3MF in both materials
            from ipmcfab.workflow.masked_slice import masked_assembly_stage

            assembly_files = masked_assembly_stage(
                loaded, parts, stock.material.name, stock.mask.name, tmp
            )
        robot = None
        if isinstance(loaded, Assembly) and spec_path is not None:
            robot = _robot_build(
                loaded,
                spec_path,
                parts,
                assembly_files,
                stock,
                tmp,
                seed,
                evaluations,
                progress,
                None if calibration is None else Path(calibration),
            )
        report(progress, 0, 1, "report")
        timeline = build_timeline(parts, robot.protocol if robot else parts[0].protocol)
        written = [str(p.relative_to(tmp)) for p in tmp.rglob("*") if p.is_file()]
        result = BuildResult(
            input=text,
            kind="robot" if robot else "part",
            name=loaded.name,
            out_dir=out,
            seed=seed,
            parts=tuple(parts),
            robot=robot,
            timeline=timeline,
            files=tuple(sorted([*written, "build.json", "index.html", "report.md"])),
            calibration=record,
        )
        blocks = report_blocks(result, tmp)
        write_file(tmp, "report.md", to_markdown(blocks))
        write_file(tmp, "index.html", to_html(blocks, f"ipmcfab build: {result.name}"))
        write_file(tmp, "build.json", json_text(summary_document(result, MARKER, __version__)))
        report(progress, 1, 1, "report")
    return result
