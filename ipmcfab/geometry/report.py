"""The ``ipmcfab shape`` job as a library call: build, measure, write, summarise.

:func:`shape_job` builds what a name refers to (shape, robot or mesh), measures each distinct
part against a printer, produces every output file in memory, and only then writes them.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ipmcfab.geometry.assembly import Assembly
from ipmcfab.geometry.export import assembly_file, part_files, write_files
from ipmcfab.geometry.inputs import load_face_groups, load_input
from ipmcfab.geometry.part import Part
from ipmcfab.geometry.printability import assess_printability
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.resources import list_names, shapes_dir
from ipmcfab.specs.base import load_toml
from ipmcfab.specs.printer import Printer, load_printer

__all__ = ["part_summary", "shape_job", "list_presets"]


def part_summary(part: Part, printer: Printer) -> dict[str, Any]:
    """Summary of a part: volume, area, thinnest wall, bounding box, regions, printability."""
    bounds = np.asarray(part.mesh.bounds, dtype=float)
    printability = assess_printability(
        part.mesh,
        printer.nozzle_diameter_mm,
        (printer.build_x_mm, printer.build_y_mm, printer.build_z_mm),
    )
    closed_form = {
        key: part.info[key]
        for key in ("volume_mm3", "exterior_area_mm2", "interior_area_mm2")
        if key in part.info
    }
    return {
        "name": part.name,
        "kind": part.kind,
        "volume_mm3": part.volume_mm3,
        "area_mm2": float(part.mesh.area),
        "plated_area_mm2": part.plated_area_mm2,
        "min_wall_mm": printability.min_wall_mm,
        "bbox_mm": {
            "min": bounds[0].tolist(),
            "max": bounds[1].tolist(),
            "size": (bounds[1] - bounds[0]).tolist(),
        },
        "n_faces": len(part.mesh.faces),
        "watertight": bool(part.mesh.is_watertight),
        "regions": [
            {
                "name": r.name,
                "side": r.side,
                "pair": r.pair,
                "polarity": r.polarity,
                "area_mm2": part.region_area_mm2(r.index),
            }
            for r in part.regions
        ],
        "closed_form": closed_form,
        "printability": {"printer": printer.name, **printability.summary()},
        "repairs": part.info.get("repairs", []),
    }


def shape_job(
    name: str,
    out_dir: str | Path,
    overrides: Iterable[str] = (),
    printer: str = "ipmc-printer",
    progress: ProgressCallback | None = None,
    face_groups: str | Path | None = None,
) -> dict[str, Any]:
    """Build ``name`` (preset, spec file or mesh), write its files into ``out_dir``.

    Writes ``<part>.stl``, ``<part>.regions.ply``, ``<part>.regions.json`` for every distinct
    part, plus ``<robot>.3mf`` for a robot. ``face_groups`` names a JSON file of electrode
    regions for a mesh (region name -> face indices). Returns the summary (JSON-ready); nothing is
    written if anything fails.
    """
    printer_spec = load_printer(printer)
    report(progress, 0, 3, "building")
    groups = None if face_groups is None else load_face_groups(face_groups)
    built = load_input(name, overrides, groups)
    parts = built.parts if isinstance(built, Assembly) else {"part": built}
    files: dict[str, bytes] = {}
    summaries: dict[str, Any] = {}
    report(progress, 1, 3, "measuring")
    for role, part in parts.items():
        files.update(part_files(part))
        summaries[role] = part_summary(part, printer_spec)
    if isinstance(built, Assembly):
        files.update(assembly_file(built.name, built.parts, built.modules))
    report(progress, 2, 3, "writing")
    written = [str(p) for p in write_files(out_dir, files)]
    report(progress, 3, 3, "done")
    if isinstance(built, Assembly):
        return {
            "name": built.name,
            "kind": "robot",
            "chain": built.spec.chain,
            "files": written,
            "parts": summaries,
            "modules": [
                {"letter": letter, "part": parts[key].name, "x_mm": float(matrix[0, 3])}
                for letter, key, matrix in built.modules
            ],
            "length_mm": built.info["length_mm"],
        }
    return {**summaries["part"], "files": written}


def list_presets() -> list[dict[str, str]]:
    """The presets in ``shapes/``: name, kind and the first line of the file's comment."""
    result = []
    for stem in list_names(shapes_dir()):
        path = shapes_dir() / f"{stem}.toml"
        first = next(
            (
                line.lstrip("# ").strip()
                for line in path.read_text(encoding="utf-8").splitlines()
                if line.startswith("#")
            ),
            "",
        )
        result.append({"name": stem, "kind": str(load_toml(path).get("kind", "?")), "about": first})
    return result
