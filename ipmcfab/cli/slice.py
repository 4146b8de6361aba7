"""`ipmcfab slice` and `ipmcfab gcode-info`: G-code for a part, and what a G-code file does."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from ipmcfab.cli.app import app, print_json, progress_bar
from ipmcfab.errors import SliceError
from ipmcfab.io import atomic_directory, atomic_write_files

if TYPE_CHECKING:
    from ipmcfab.slicer import GcodeInfo

__all__ = ["slice_command", "gcode_info"]


def _one_blas_thread() -> None:
    """Ask OpenBLAS for one thread, before numpy loads it (a user's own setting stands).

    Slicing does no BLAS work, and OpenBLAS starting a thread per core at load cost ~60 ms of
    CPU per run (measured with ``python -X importtime`` and hyperfine on two cores).
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _finite(value: Any) -> Any:
    """``value`` with every NaN or infinity replaced by None: JSON has no such numbers."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _info_lines(info: GcodeInfo) -> list[str]:
    lo, hi = info.bbox_min_mm, info.bbox_max_mm
    mass = "-" if info.filament_g is None else f"{info.filament_g:.3f} g"
    hours, rest = divmod(int(round(info.estimated_time_s)), 3600)
    return [
        f"  layers              {info.layers}",
        f"  filament            {info.filament_mm:.1f} mm, {info.filament_mm3:.1f} mm^3, {mass}",
        f"  estimated time      {hours} h {rest // 60:02d} min (moves at feed, no acceleration)",
        f"  bbox                x {lo[0]:.2f}..{hi[0]:.2f}  y {lo[1]:.2f}..{hi[1]:.2f}  "
        f"z {lo[2]:.2f}..{hi[2]:.2f} mm",
        f"  max temperatures    nozzle {info.max_nozzle_temp_c:g} C, bed {info.max_bed_temp_c:g} C",
        f"  max flow            {info.max_volumetric_flow_mm3_s:.3f} mm^3/s "
        f"(filament feed {info.max_filament_feed_mm_s:.3f} mm/s)",
        f"  retractions         {info.retractions}",
        *_left_out_lines(info),
        *_tool_lines(info),
    ]


def _tool_lines(info: GcodeInfo) -> list[str]:
    """Per-tool lines of a multi-tool program (none for one tool)."""
    if not info.tools:
        return []
    lines = [
        f"  tool changes        {info.tool_changes} ({info.max_tool_changes_per_layer} per "
        "layer at most)"
    ]
    for t in info.tools:
        mass = "-" if t.filament_g is None else f"{t.filament_g:.3f} g"
        standby = "-" if t.standby_temp_c is None else f"{t.standby_temp_c:g} C"
        waits = f"{t.reheat_wait_s / 60:.1f} min" if math.isfinite(t.reheat_wait_s) else "-"
        lines.append(
            f"  T{t.tool}                  part {t.part_mm3:.1f} mm^3, tower/prime "
            f"{t.auxiliary_mm3:.1f} mm^3, filament {t.filament_mm:.1f} mm ({mass}); "
            f"{t.estimated_time_s / 60:.1f} min moving, reheat waits <= {waits}; "
            f"{t.max_nozzle_temp_c:g} C, standby {standby}; "
            f"max flow {t.max_volumetric_flow_mm3_s:.3f} mm^3/s"
        )
    return lines


def _left_out_lines(info: GcodeInfo) -> list[str]:
    if info.left_out_mm2 is None or info.left_out_layers is None or not info.left_out_bbox_mm:
        return []
    x0, y0, x1, y1 = info.left_out_bbox_mm
    first, last = info.left_out_layers
    return [
        f"  left out            {info.left_out_mm2:.3g} mm^2 ({info.left_out_mm3:.3g} mm^3) "
        f"on layers {first}-{last}, x {x0:.2f}..{x1:.2f} y {y0:.2f}..{y1:.2f} mm"
    ]


@app.command("slice")
def slice_command(
    source: str = typer.Argument(..., help="Shape/robot spec (.toml), preset name, or mesh file."),
    out: str = typer.Option(
        None, "-o", "--out", help="G-code file (a folder for a robot); default <input>.gcode."
    ),
    material: str = typer.Option("xr-resin", "--material", help="Material name or .toml path."),
    printer: str = typer.Option("ipmc-printer", "--printer", help="Printer name or .toml path."),
    layer_height_mm: float = typer.Option(0.1, "--layer-height-mm", help="Layer height (mm)."),
    set_: list[str] = typer.Option(
        [],
        "--set",
        help="key=value: a slicer setting (perimeters=3), material.<field>, printer.<field>, "
        "or a field of the input spec.",
    ),
    preview: Path = typer.Option(None, "--preview", help="Also write a PNG of the toolpaths."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    strict: bool = typer.Option(
        False,
        "--strict",
        help="Refuse a part with features narrower than the minimum bead instead of leaving "
        "them out with a warning.",
    ),
    mask_material: str | None = typer.Option(
        None,
        "--mask-material",
        help="Print the electrode gaps with this mask material as tool T1 (e.g. fep-mask); "
        "see docs/masking.md.",
    ),
    mask_mode: str | None = typer.Option(
        None,
        "--mask-mode",
        help="With --mask-material: 'through-wall' (an insulating strip, the default) or 'skin'.",
    ),
) -> None:
    """Slice a part (or each distinct part of a robot) into G-code for the printer.

    Walls, fins, ribs and tips too narrow for a loop get one bead of their own width; what is
    narrower than the minimum bead is left out, with one warning line per part saying where
    and how much.
    """
    _one_blas_thread()
    from ipmcfab.slicer import analyze_gcode, preview_png, slice_input

    if mask_mode is not None or mask_material is not None:  # refused before minutes of slicing
        from ipmcfab.slicer.mask import resolve_mask_mode

        resolve_mask_mode(mask_mode, mask_material)
    if preview is not None and preview.is_dir():  # before minutes of slicing, not after
        raise SliceError(f"--preview {preview} is a folder: give a file name ending in .png")
    with progress_bar("slicing", enabled=not quiet) as progress:
        if mask_material is None:
            job: Any = slice_input(
                source, material, printer, layer_height_mm, tuple(set_), progress, strict=strict
            )
        else:  # the mask modules load only when a mask is asked for
            from ipmcfab.workflow.masked_slice import slice_masked_input

            job = slice_masked_input(
                source,
                mask_material,
                material,
                printer,
                layer_height_mm,
                tuple(set_),
                progress,
                strict,
                mask_mode,
            )
    stem = Path(str(source)).stem
    # Everything (G-code and previews) is rendered first and written together, so a bad
    # --preview path leaves no new G-code behind either.
    pngs: dict[Path, bytes] = {}
    if preview is not None:
        for r in job.results:
            png = preview if not job.is_robot else preview.with_name(f"{preview.stem}-{r.name}.png")
            if png.is_dir():
                raise SliceError(f"--preview {png} is a folder: give a file name ending in .png")
            title = f"{r.name}: {job.material.name} on {job.printer.name}"
            if mask_material is None:
                pngs[png] = preview_png(r.layers, title)
            else:
                from ipmcfab.workflow.masked_slice import masked_preview_png

                pngs[png] = masked_preview_png(r, f"{title}, mask {job.mask.name} (T1)")
    files: list[tuple[Path, str]] = []
    if job.is_robot:
        folder = Path(out) if out is not None else Path(f"{stem}-gcode")
        if folder.exists() and not folder.is_dir():
            raise SliceError(f"-o {folder} is a file: a robot's G-code goes into a folder")
        # merge: the folder may hold the user's other files (shape output); keep them.
        with atomic_directory(folder, merge=True) as tmp:
            atomic_write_files(
                {**{tmp / f"{r.name}.gcode": r.gcode.encode() for r in job.results}, **pngs}
            )
        files = [(folder / f"{r.name}.gcode", r.gcode) for r in job.results]
    else:
        # "gcode/" names a folder even before it exists (Path drops the slash): refuse it too.
        if out is not None and out.endswith(("/", os.sep)):
            raise SliceError(f"-o {out} is a folder: give a file name ending in .gcode")
        target = Path(out) if out is not None else Path(f"{stem}.gcode")
        if target.is_dir():
            raise SliceError(f"-o {target} is a folder: give a file name ending in .gcode")
        atomic_write_files({target: job.results[0].gcode.encode(), **pngs})
        files = [(target, job.results[0].gcode)]
    for r in job.results:
        if r.left_out is not None:
            typer.echo(f"warning: {r.left_out.warning(r.name)}", err=True)
    for png in pngs:
        typer.echo(f"wrote {png}")
    for (path, text), r in zip(files, job.results, strict=True):
        info = analyze_gcode(text)
        made = job.material.name
        if mask_material is not None:
            made += f" + mask {job.mask.name} (T1)"
        typer.echo(f"wrote {path}  ({r.name}, {made} on {job.printer.name})")
        for line in _info_lines(info):
            typer.echo(line)


@app.command("gcode-info")
def gcode_info(
    path: Path = typer.Argument(..., help="A G-code file (from ipmcfab or any slicer)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Layers, filament, time, bounding box, temperatures, flow and retractions of a G-code file."""
    _one_blas_thread()
    from ipmcfab.slicer import analyze_gcode

    if not path.is_file():
        raise SliceError(f"{path}: no such file")
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise SliceError(f"{path}: cannot read as text G-code: {exc}") from exc
    info = analyze_gcode(text)
    if as_json:
        print_json(_finite({"file": str(path), **info.as_dict()}))
        return
    typer.echo(f"{path}")
    for line in _info_lines(info):
        typer.echo(line)
