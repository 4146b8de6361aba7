"""Stage 1, layers: the mesh's cross-sections at mid-layer heights, holes included.

The mesh is handed to manifold3d once and cut at every mid-layer height; each cut's contours
(counter-clockwise outlines, clockwise holes) become shapely polygons by even-odd nesting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import manifold3d
import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ipmcfab.errors import MeshError, SliceError
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.slicer.meshes import SolidMesh

__all__ = [
    "Layers",
    "layer_tops_mm",
    "slice_layers",
    "contours_to_geometry",
    "to_manifold",
    "COLLINEAR_MM",
]

#: Tolerance for dropping collinear section vertices (mm); far below any printed feature.
COLLINEAR_MM = 1e-5

#: Decimals (of a mm) section vertices are rounded to. assumption: 1 nm, a ten-thousandth of
#: COLLINEAR_MM; it removes the 1e-14 mm noise manifold3d's cuts carry from height to height.
SNAP_DECIMALS = 6


@dataclass(frozen=True)
class Layers:
    """The sections of a part.

    top_z_mm : (n,) float, nozzle height of each layer (mm).
    height_mm : (n,) float, thickness of each layer (mm).
    sections : n shapely (Multi)Polygons, the solid at mid-layer ``top_z_mm - height_mm / 2``.
    """

    top_z_mm: NDArray[np.float64]
    height_mm: NDArray[np.float64]
    sections: tuple[BaseGeometry, ...]

    def __len__(self) -> int:
        return len(self.sections)

    @property
    def mid_z_mm(self) -> NDArray[np.float64]:
        """(n,) mid-layer heights (mm), where the sections are taken."""
        return self.top_z_mm - self.height_mm / 2


def layer_tops_mm(
    part_height_mm: float, layer_height_mm: float, first_layer_mm: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(top_z_mm, height_mm)``, each ``(n,)``, for a part ``part_height_mm`` tall.

    The first layer is ``first_layer_mm``; the rest share the remaining height equally in as
    few layers as keep each at most ``layer_height_mm``, so the last layer ends at the part's
    top (the deposited volume then matches the part's).
    """
    if part_height_mm <= first_layer_mm * 0.5:
        raise SliceError(
            f"part is {part_height_mm:.3f} mm tall, less than half the first layer "
            f"({first_layer_mm} mm): nothing to print"
        )
    rest = part_height_mm - first_layer_mm
    if rest <= layer_height_mm * 0.5:
        return np.array([part_height_mm]), np.array([part_height_mm])
    count = max(1, math.ceil(rest / layer_height_mm - 1e-6))
    h = rest / count
    heights = np.concatenate([[first_layer_mm], np.full(count, h)])
    return np.cumsum(heights), heights


def contours_to_geometry(contours: list[NDArray[np.float64]]) -> BaseGeometry:
    """Turn closed contours (each ``(k, 2)``) into one polygonal geometry by even-odd nesting."""
    rings = [c for c in contours if len(c) >= 3]
    if not rings:
        return shapely.Polygon()
    polys = shapely.make_valid(np.array([shapely.Polygon(r) for r in rings], dtype=object))
    if len(polys) == 1:
        return polys[0]
    # Outlines are counter-clockwise and holes clockwise: the solid is the union of the
    # outlines minus the union of the holes, unless an island sits inside a hole; even-odd
    # (XOR) nesting is right in every case.
    ccw = np.array([shapely.LinearRing(r).is_ccw for r in rings])
    if ccw.sum() == 1 and ccw[0]:
        return shapely.difference(polys[0], shapely.union_all(polys[1:]))
    out = polys[0]
    for p in polys[1:]:
        out = shapely.symmetric_difference(out, p)
    return out


def to_manifold(mesh: SolidMesh) -> manifold3d.Manifold:
    """``mesh`` as a manifold3d solid; a :class:`MeshError` if it is not a closed solid."""
    m = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.asarray(mesh.vertices, dtype=np.float32),
            tri_verts=np.asarray(mesh.faces, dtype=np.uint32),
        )
    )
    if m.status() != manifold3d.Error.NoError:
        raise MeshError(f"mesh is not a closed solid ({m.status().name}): repair it first")
    return m


def slice_layers(
    mesh: SolidMesh,
    layer_height_mm: float,
    first_layer_mm: float,
    progress: ProgressCallback | None = None,
) -> Layers:
    """Cut ``mesh`` (mm, resting on z = 0) at every mid-layer height.

    Returns :class:`Layers`; layers whose section is empty are kept (empty geometry) so that
    layer numbers stay aligned with heights.
    """
    height = float(mesh.bounds[1, 2])
    tops, heights = layer_tops_mm(height, layer_height_mm, first_layer_mm)
    solid = to_manifold(mesh)
    sections = []
    for i, z in enumerate(tops - heights / 2):
        contours = solid.slice(float(z)).to_polygons()
        # Dropping collinear vertices (1e-5 mm) removes the crossings of the side walls'
        # diagonal edges, which move with z: a prism's sections become identical, and the
        # toolpath stage plans each distinct section once.
        sections.append(contours_to_geometry([np.asarray(c) for c in contours]))
        if i % 16 == 0:
            report(progress, i, len(tops), "slicing layers")
    return Layers(top_z_mm=tops, height_mm=heights, sections=tuple(_without_collinear(sections)))


def _without_collinear(sections: list[BaseGeometry]) -> list[BaseGeometry]:
    """``sections`` with vertices within COLLINEAR_MM of their neighbours' line dropped, and
    the rest rounded to SNAP_DECIMALS."""
    raw = np.array(sections, dtype=object)
    # Simplifying without keeping topology is five times faster. GEOS still returns valid
    # polygons; what differs is that a ring thinner than 1e-5 mm vanishes (a sliver hole is no
    # loss). A section that vanishes whole, or comes back invalid, is redone keeping topology.
    # Rounding makes the sections of a prism identical to the last bit (manifold3d's cuts of
    # one vertical wall differ by 1e-14 mm from height to height), so each distinct island is
    # planned once; a section that rounding would make invalid keeps its own coordinates.
    simple = shapely.simplify(raw, COLLINEAR_MM, preserve_topology=False)
    bad = ~shapely.is_valid(simple) | (shapely.is_empty(simple) & ~shapely.is_empty(raw))
    if bad.any():
        simple[bad] = shapely.simplify(raw[bad], COLLINEAR_MM)
    out = shapely.transform(simple, lambda xy: np.round(xy, SNAP_DECIMALS))
    kept = ~shapely.is_valid(out)
    out[kept] = simple[kept]
    return list(out)
