"""Writing parts and assemblies: STL, region-coloured PLY, regions JSON, 3MF assembly.

Every file goes through :mod:`ipmcfab.io`'s atomic writers, and all content is produced before
the first file is written; the files are written all together or not at all, so an error
leaves no partial output and no file changed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
import trimesh.visual

from ipmcfab.geometry.part import Part
from ipmcfab.geometry.threemf import threemf_bytes
from ipmcfab.io import atomic_write_files, check_output_folder

__all__ = [
    "REGION_COLOURS",
    "region_colours",
    "regions_document",
    "part_files",
    "assembly_file",
    "object_labels",
    "write_files",
]

#: RGB of region index i (cycled); index 0, the unplated region of generated parts, is grey.
REGION_COLOURS = np.array(
    [
        [160, 160, 160],
        [214, 39, 40],
        [31, 119, 180],
        [44, 160, 44],
        [255, 127, 14],
        [148, 103, 189],
        [23, 190, 207],
        [227, 119, 194],
        [188, 189, 34],
        [140, 86, 75],
    ],
    dtype=np.uint8,
)


def region_colours(part: Part) -> np.ndarray:
    """(n_faces, 4) uint8 RGBA colour of every face by its region."""
    rgb = REGION_COLOURS[part.face_regions % len(REGION_COLOURS)]
    return np.hstack([rgb, np.full((len(rgb), 1), 255, dtype=np.uint8)])


def regions_document(part: Part) -> dict[str, Any]:
    """The regions JSON: for each region its faces, area (mm^2), side, pair and polarity."""
    regions = []
    for region in part.regions:
        faces = np.flatnonzero(part.face_regions == region.index)
        regions.append(
            {
                "index": region.index,
                "name": region.name,
                "side": region.side,
                "pair": region.pair,
                "polarity": region.polarity,
                "area_mm2": part.region_area_mm2(region.index),
                "faces": faces.tolist(),
            }
        )
    return {
        "part": part.name,
        "kind": part.kind,
        "n_faces": len(part.face_regions),
        "regions": regions,
    }


def part_files(part: Part) -> dict[str, bytes]:
    """File name -> content for a part: ``<name>.stl``, ``.regions.ply``, ``.regions.json``."""
    coloured = trimesh.Trimesh(part.mesh.vertices, part.mesh.faces, process=False)
    coloured.visual = trimesh.visual.ColorVisuals(coloured, face_colors=region_colours(part))
    return {
        f"{part.name}.stl": _as_bytes(part.mesh.export(file_type="stl")),
        f"{part.name}.regions.ply": _as_bytes(coloured.export(file_type="ply")),
        f"{part.name}.regions.json": _regions_json(regions_document(part)).encode("utf-8"),
    }


def _regions_json(doc: dict[str, Any]) -> str:
    """The regions document with one region per line (face lists stay compact)."""
    head = {k: v for k, v in doc.items() if k != "regions"}
    lines = ",\n".join("  " + json.dumps(region) for region in doc["regions"])
    return json.dumps(head)[:-1] + ', "regions": [\n' + lines + "\n]}\n"


def _as_bytes(data: object) -> bytes:
    if isinstance(data, bytes):
        return data
    if isinstance(data, str):
        return data.encode("utf-8")
    raise TypeError(f"exporter returned {type(data).__name__}, not bytes")


def object_labels(parts: dict[str, Part]) -> dict[str, str]:
    """The 3MF object label of each part by key: its name, or its key if two parts share one."""
    names = [part.name for part in parts.values()]
    unique = len(set(names)) == len(names)
    return {key: (part.name if unique else key) for key, part in parts.items()}


def assembly_file(
    name: str, parts: dict[str, Part], modules: list[tuple[str, str, np.ndarray]]
) -> dict[str, bytes]:
    """``<name>.3mf``: each distinct part once as an object, one build item per module.

    Objects are named after their parts (``linear-actuator``), items ``<k>-<letter>-<part>``.
    """
    label = object_labels(parts)
    meshes = {label[key]: part.mesh for key, part in parts.items()}
    items = [
        (f"{k}-{letter}-{label[key]}", label[key], matrix)
        for k, (letter, key, matrix) in enumerate(modules)
    ]
    return {f"{name}.3mf": threemf_bytes(meshes, items)}


def write_files(out_dir: str | Path, files: dict[str, bytes]) -> list[Path]:
    """Write every file into ``out_dir``, all together or none; return the paths written.

    Raises:
        OutputError: ``out_dir`` or one of the files breaks the output policy of
            :mod:`ipmcfab.io` (a folder in the way, an input of the run, a campaign folder)
            or cannot be written; then no file was changed.
    """
    out = check_output_folder(out_dir, files)
    return atomic_write_files({out / name: data for name, data in files.items()})
