"""A small 3MF (3D Manufacturing Format core spec) writer and reader.

trimesh's own 3MF support needs networkx and lxml, which ipmcfab does not depend on; a 3MF file
is a zip of XML, which the standard library handles. The writer stores each distinct mesh once
as a mesh ``<object>``, then one ``<object>`` per placed module holding a ``<component>`` that
refers to its mesh with the module's 3x4 transform, and one ``<build><item>`` per module: an
assembly keeps one object per module without repeating meshes. The reader resolves
components and transforms.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Sequence
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import trimesh

from ipmcfab.errors import MeshError

__all__ = ["threemf_bytes", "read_threemf"]

_NS = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
    '<Default Extension="rels" '
    'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
    '<Default Extension="model" '
    'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
    "</Types>"
)
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
    '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
    'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
    "</Relationships>"
)


def _transform_text(matrix: np.ndarray) -> str:
    # 3MF uses row vectors: p' = [x y z 1] M with M 4x3, so M's first rows are R^T, then t.
    m = np.asarray(matrix, dtype=float)
    values = np.vstack([m[:3, :3].T, m[:3, 3]]).ravel()
    return " ".join(f"{v:.9g}" for v in values)


def _transform_matrix(text: str | None, scale: float) -> np.ndarray:
    matrix = np.eye(4)
    if text:
        values = np.array([float(v) for v in text.split()], dtype=float).reshape(4, 3)
        matrix[:3, :3] = values[:3].T
        matrix[:3, 3] = values[3] * scale
    return matrix


def _mesh_element(parent: ElementTree.Element, mesh: trimesh.Trimesh) -> None:
    mesh_el = ElementTree.SubElement(parent, f"{{{_NS}}}mesh")
    vertices = ElementTree.SubElement(mesh_el, f"{{{_NS}}}vertices")
    for x, y, z in np.asarray(mesh.vertices, dtype=float):
        ElementTree.SubElement(
            vertices, f"{{{_NS}}}vertex", {"x": f"{x:.9g}", "y": f"{y:.9g}", "z": f"{z:.9g}"}
        )
    triangles = ElementTree.SubElement(mesh_el, f"{{{_NS}}}triangles")
    for a, b, c in np.asarray(mesh.faces, dtype=np.int64):
        ElementTree.SubElement(
            triangles, f"{{{_NS}}}triangle", {"v1": str(a), "v2": str(b), "v3": str(c)}
        )


def threemf_bytes(
    objects: dict[str, trimesh.Trimesh],
    items: Sequence[tuple[str, str | tuple[str, ...], np.ndarray]],
    materials: dict[str, tuple[str, str]] | None = None,
) -> bytes:
    """Encode meshes and their placements as a 3MF file.

    objects : name -> mesh (mm), each stored once. items : (module name, object name or names,
    (4, 4) transform) per placed module; each becomes an object of its own, with one component
    per object named (a part and its mask: one module of a two-material print). materials :
    object name -> (material name, display colour "#RRGGBB"), written as the core spec's
    ``<basematerials>`` and each object's ``pid``/``pindex`` (a two-material print); None
    writes none. Returns the zip's bytes.
    """
    ElementTree.register_namespace("", _NS)
    model = ElementTree.Element(f"{{{_NS}}}model", {"unit": "millimeter"})
    resources = ElementTree.SubElement(model, f"{{{_NS}}}resources")
    ids: dict[str, str] = {}
    first = 1
    index: dict[str, int] = {}
    if materials:
        first = 2  # id 1 is the material group
        group = ElementTree.SubElement(resources, f"{{{_NS}}}basematerials", {"id": "1"})
        bases: dict[tuple[str, str], int] = {}  # one base per material, however many objects
        for name, (material, colour) in materials.items():
            if (material, colour) not in bases:
                bases[(material, colour)] = len(bases)
                ElementTree.SubElement(
                    group,
                    f"{{{_NS}}}base",
                    {"name": material, "displaycolor": f"{colour.upper()}FF"},
                )
            index[name] = bases[(material, colour)]
    for number, (name, mesh) in enumerate(objects.items(), start=first):
        ids[name] = str(number)
        attrs = {"id": str(number), "name": name, "type": "model"}
        if name in index:
            attrs |= {"pid": "1", "pindex": str(index[name])}
        obj = ElementTree.SubElement(resources, f"{{{_NS}}}object", attrs)
        _mesh_element(obj, mesh)
    build = ElementTree.Element(f"{{{_NS}}}build")
    for number, (item_name, object_names, matrix) in enumerate(items, start=len(objects) + first):
        named = (object_names,) if isinstance(object_names, str) else object_names
        for object_name in named:
            if object_name not in ids:
                raise ValueError(f"item {item_name!r} names unknown object {object_name!r}")
        module = ElementTree.SubElement(
            resources,
            f"{{{_NS}}}object",
            {"id": str(number), "name": item_name, "type": "model"},
        )
        components = ElementTree.SubElement(module, f"{{{_NS}}}components")
        for object_name in named:
            ElementTree.SubElement(
                components,
                f"{{{_NS}}}component",
                {"objectid": ids[object_name], "transform": _transform_text(matrix)},
            )
        ElementTree.SubElement(
            build, f"{{{_NS}}}item", {"objectid": str(number), "partnumber": item_name}
        )
    model.append(build)
    xml = ElementTree.tostring(model, encoding="utf-8", xml_declaration=True)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, text in (
            ("[Content_Types].xml", _CONTENT_TYPES),
            ("_rels/.rels", _RELS),
            ("3D/3dmodel.model", xml),
        ):
            # A fixed timestamp, so the same assembly gives the same bytes on every run.
            entry = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            archive.writestr(entry, text, compress_type=zipfile.ZIP_DEFLATED)
    return buffer.getvalue()


def read_threemf(path: str | Path) -> list[tuple[str, trimesh.Trimesh]]:
    """Read every build item of a 3MF file as (name, mesh in mm with its transforms applied)."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            names = [n for n in archive.namelist() if n.lower().endswith(".model")]
            if not names:
                raise MeshError(f"{path}: not a 3MF file: no 3D model part inside")
            root = ElementTree.fromstring(archive.read(names[0]))
    except (zipfile.BadZipFile, ElementTree.ParseError, OSError) as exc:
        raise MeshError(f"{path}: cannot read 3MF: {exc}") from exc
    ns = {"m": root.tag.split("}")[0].strip("{")} if root.tag.startswith("{") else {"m": ""}
    prefix = "m:" if ns["m"] else ""
    scale = {"micron": 1e-3, "millimeter": 1.0, "centimeter": 10.0, "meter": 1000.0}.get(
        root.get("unit", "millimeter"), 1.0
    )
    elements = {
        str(obj.get("id")): obj for obj in root.iterfind(f"{prefix}resources/{prefix}object", ns)
    }

    def resolve(key: str, depth: int = 0) -> trimesh.Trimesh:
        if key not in elements or depth > 16:
            raise MeshError(f"{path}: refers to missing (or cyclic) object {key}")
        obj = elements[key]
        mesh_el = obj.find(f"{prefix}mesh", ns)
        if mesh_el is not None:
            return _read_mesh(mesh_el, prefix, ns, scale, path, key)
        parts = []
        for comp in obj.iterfind(f"{prefix}components/{prefix}component", ns):
            child = resolve(str(comp.get("objectid")), depth + 1).copy()
            child.apply_transform(_transform_matrix(comp.get("transform"), scale))
            parts.append(child)
        if not parts:
            raise MeshError(f"{path}: object {key} has neither a mesh nor components")
        joined = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
        if not isinstance(joined, trimesh.Trimesh):
            raise MeshError(f"{path}: object {key} holds no triangles")
        return joined

    result = []
    for item in root.iterfind(f"{prefix}build/{prefix}item", ns):
        key = str(item.get("objectid"))
        placed = resolve(key).copy()
        placed.apply_transform(_transform_matrix(item.get("transform"), scale))
        name = item.get("partnumber") or elements[key].get("name") or f"object-{key}"
        result.append((name, placed))
    if not result:
        raise MeshError(f"{path}: 3MF has no build items")
    return result


def _read_mesh(
    mesh_el: ElementTree.Element,
    prefix: str,
    ns: dict[str, str],
    scale: float,
    path: Path,
    key: str,
) -> trimesh.Trimesh:
    vertices = np.array(
        [
            [float(v.get("x", 0)), float(v.get("y", 0)), float(v.get("z", 0))]
            for v in mesh_el.iterfind(f"{prefix}vertices/{prefix}vertex", ns)
        ],
        dtype=float,
    ).reshape(-1, 3)
    faces = np.array(
        [
            [int(t.get("v1", 0)), int(t.get("v2", 0)), int(t.get("v3", 0))]
            for t in mesh_el.iterfind(f"{prefix}triangles/{prefix}triangle", ns)
        ],
        dtype=np.int64,
    ).reshape(-1, 3)
    if faces.size and (faces.max() >= len(vertices) or faces.min() < 0):
        raise MeshError(f"{path}: object {key} has a triangle index out of range")
    return trimesh.Trimesh(vertices * scale, faces, process=False)
