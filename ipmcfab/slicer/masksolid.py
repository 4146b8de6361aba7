"""The two materials of a masked print as solids: the part without its strips, and the mask.

Each layer's mask region (what T1 was given) is extruded over the layer's height and the
layers are united; the part material's solid is the part minus that. Both are in the part's
own frame (the STL's), for the 3MF (:func:`~ipmcfab.geometry.threemf.threemf_bytes`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import manifold3d
import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from ipmcfab.slicer.layers import to_manifold
from ipmcfab.slicer.masked import MaskedSliceResult

if TYPE_CHECKING:
    import trimesh

__all__ = ["material_solids"]


def _cross_section(polygons: list[Polygon]) -> manifold3d.CrossSection:
    contours = []
    for p in (orient(q, 1.0) for q in polygons):  # exterior CCW, holes CW: the Positive rule
        contours.append(np.asarray(p.exterior.coords[:-1], dtype=float))
        contours += [np.asarray(r.coords[:-1], dtype=float) for r in p.interiors]
    return manifold3d.CrossSection(contours)


def _to_trimesh(m: manifold3d.Manifold, shift: np.ndarray) -> trimesh.Trimesh:
    import trimesh

    mesh = m.to_mesh()
    vertices = np.asarray(mesh.vert_properties, dtype=float)[:, :3] + shift
    return trimesh.Trimesh(vertices, np.asarray(mesh.tri_verts, dtype=np.int64), process=True)


def material_solids(result: MaskedSliceResult) -> tuple[trimesh.Trimesh, trimesh.Trimesh]:
    """(part material, mask) solids of ``result``, in the part's frame (mm)."""
    prisms = []
    for layer in result.layers:
        polys = [p for p in shapely.get_parts(layer.strip) if isinstance(p, Polygon) and p.area > 0]
        if not polys:
            continue
        prism = _cross_section(polys).extrude(layer.height_mm)
        prisms.append(prism.translate((0.0, 0.0, layer.top_z_mm - layer.height_mm)))
    whole = to_manifold(result.solid)
    mask = manifold3d.Manifold.batch_boolean(prisms, manifold3d.OpType.Add)
    body = whole - mask
    shift = -np.asarray(result.offset_mm, dtype=float)
    return _to_trimesh(body, shift), _to_trimesh(mask, shift)
