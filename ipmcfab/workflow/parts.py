"""Build stages of one distinct part: geometry files, G-code and its summary, wet protocol.

Each stage writes its files under ``parts/<part name>/`` of the (temporary) build folder and
returns what the report needs. Every number comes from the stage's own package: the slicer
slices and analyses, the process module plans; nothing is recomputed here.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ipmcfab.geometry import Assembly, Part, part_files
from ipmcfab.io import atomic_write_bytes, atomic_write_text
from ipmcfab.process.protocol import Protocol, plan_protocol
from ipmcfab.progress import ProgressCallback
from ipmcfab.slicer import GcodeInfo, SliceSettings, analyze_gcode, preview_png, slice_part
from ipmcfab.slicer.mask import DEFAULT_MASK_MODE, MaskMode, MaskPlan
from ipmcfab.specs.chemistry import ChemistryRecipe
from ipmcfab.specs.mask import MaskMaterial
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer

__all__ = [
    "part_folder",
    "write_file",
    "json_text",
    "distinct_parts",
    "geometry_stage",
    "Stock",
    "slice_stage",
    "protocol_stage",
]


@dataclass(frozen=True)
class Stock:
    """What every part is made of and on: material, printer, chemistry, slicer settings."""

    material: Material
    printer: Printer
    recipe: ChemistryRecipe
    settings: SliceSettings
    mask: MaskMaterial | None = None
    mask_mode: MaskMode = DEFAULT_MASK_MODE


def part_folder(part: Part) -> str:
    """Folder of a part's files, relative to the build folder."""
    return f"parts/{part.name}"


def write_file(out: Path, relative: str, data: bytes | str) -> str:
    """Write ``data`` atomically to ``out / relative``; return ``relative``."""
    if isinstance(data, str):
        atomic_write_text(out / relative, data)
    else:
        atomic_write_bytes(out / relative, data)
    return relative


def json_text(obj: Any) -> str:
    """Indented JSON with a final newline (stable key order as given)."""
    return json.dumps(obj, indent=1, default=float) + "\n"


def distinct_parts(loaded: Part | Assembly) -> list[tuple[Part, tuple[str, ...]]]:
    """Each distinct part with the role of every printed copy, rear to front.

    A lone part has one copy with role ``"part"``; a robot's copies are ``"leg 1 (rear)"``,
    ``"body 1"``, ..., ``"leg 2 (front)"``.
    """
    if isinstance(loaded, Part):
        return [(loaded, ("part",))]
    roles: dict[str, list[str]] = {key: [] for key in loaded.parts}
    seen: Counter[str] = Counter()
    n = len(loaded.modules)
    for position, (letter, key, _) in enumerate(loaded.modules):
        kind = "leg" if letter == "L" else "body"
        seen[kind] += 1
        where = " (rear)" if position == 0 else " (front)" if position == n - 1 else ""
        roles[key].append(f"{kind} {seen[kind]}{where}")
    return [(loaded.parts[key], tuple(r)) for key, r in roles.items() if r]


def geometry_stage(part: Part, out: Path) -> dict[str, str]:
    """Write the part's STL, region-coloured PLY and regions JSON (geometry's exporters)."""
    folder = part_folder(part)
    files = part_files(part)
    roles = {".stl": "stl", ".regions.ply": "regions_ply", ".regions.json": "regions_json"}
    written: dict[str, str] = {}
    for name, data in files.items():
        role = next(r for suffix, r in roles.items() if name.endswith(suffix))
        written[role] = write_file(out, f"{folder}/{name}", data)
    return written


def slice_stage(
    part: Part,
    material: Material,
    printer: Printer,
    settings: SliceSettings,
    out: Path,
    progress: ProgressCallback | None = None,
) -> tuple[dict[str, str], GcodeInfo]:
    """Slice the part; write its G-code, a toolpath preview PNG and the ``gcode-info`` JSON.

    The summary is read back from the G-code text by the slicer's own analyser, exactly what
    ``ipmcfab gcode-info --json`` prints for the file.
    """
    result = slice_part(part, material, printer, settings, progress)
    info = analyze_gcode(result.gcode)
    title = (
        f"{part.name}: {material.name} on {printer.name}, {settings.layer_height_mm:g} mm layers"
    )
    return _write_gcode(out, part, result.gcode, preview_png(result.layers, title), info), info


def _write_gcode(
    out: Path, part: Part, gcode: str, preview: bytes, info: GcodeInfo
) -> dict[str, str]:
    """Write a part's G-code, its preview PNG and its ``gcode-info`` JSON; return their paths."""
    folder = part_folder(part)
    files = {
        "gcode": write_file(out, f"{folder}/{part.name}.gcode", gcode),
        "preview": write_file(out, f"{folder}/{part.name}.preview.png", preview),
    }
    info_doc = {"file": f"{part.name}.gcode", **info.as_dict()}
    files["gcode_info"] = write_file(
        out, f"{folder}/{part.name}.gcode-info.json", json_text(info_doc)
    )
    return files


def masked_slice_stage(
    part: Part, stock: Stock, out: Path, progress: ProgressCallback | None = None
) -> tuple[dict[str, str], GcodeInfo, MaskPlan]:
    """:func:`slice_stage` for two tools: the gaps printed in ``stock.mask`` (T1).

    stock : the build's material, printer, recipe, settings, mask and mask mode. Writes the
    same files as :func:`slice_stage`, the preview showing the mask's beads in their colour.
    """
    from ipmcfab.geometry.threemf import threemf_bytes
    from ipmcfab.process.masking import plan_mask
    from ipmcfab.slicer.masked import slice_masked
    from ipmcfab.slicer.masksolid import material_solids
    from ipmcfab.workflow.masked_slice import masked_preview_png, material_objects

    if stock.mask is None:
        raise ValueError("masked_slice_stage needs a stock with a mask material")
    folder = part_folder(part)
    nozzle = stock.printer.nozzle_diameter_mm
    plan = plan_mask(part, stock.mask, stock.recipe, stock.mask_mode, nozzle_diameter_mm=nozzle)
    result = slice_masked(part, stock.material, plan, stock.printer, stock.settings, progress)
    info = analyze_gcode(result.gcode)
    title = (
        f"{part.name}: {stock.material.name} (T0) and mask {stock.mask.name} (T1) on "
        f"{stock.printer.name}, {stock.settings.layer_height_mm:g} mm layers"
    )
    files = _write_gcode(out, part, result.gcode, masked_preview_png(result, title), info)
    body, mask = material_solids(result)
    names, objects, materials = material_objects(
        part.name, body, mask, stock.material.name, stock.mask.name
    )
    files["materials_3mf"] = write_file(
        out,
        f"{folder}/{part.name}.materials.3mf",
        threemf_bytes(objects, [(n, n, np.eye(4)) for n in names], materials),
    )
    return files, info, plan


def protocol_stage(
    item: Part | Assembly,
    material: Material,
    recipe: ChemistryRecipe,
    printer: Printer,
    gcode_part_mm3: float,
    out: Path,
    folder: str,
    progress: ProgressCallback | None = None,
    masks: dict[str, MaskPlan] | None = None,
) -> tuple[dict[str, str], Protocol]:
    """Plan the wet protocol of a part (or of a robot's pieces in one set of baths).

    gcode_part_mm3 : volume the G-code of every piece pushes, for the filament length.
    Writes ``<folder>/<name>.protocol.md`` and ``.protocol.json``.
    """
    protocol = plan_protocol(
        item,
        material,
        recipe,
        filament_diameter_mm=printer.filament_diameter_mm,
        gcode_part_mm3=gcode_part_mm3,
        progress=progress,
        masks=masks,
    )
    stem = f"{folder}/{item.name}.protocol"
    files = {
        "protocol_md": write_file(out, f"{stem}.md", protocol.to_markdown()),
        "protocol_json": write_file(out, f"{stem}.json", json_text(protocol.to_dict())),
    }
    return files, protocol
