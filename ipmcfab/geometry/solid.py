"""Extruded bands, boxes and booleans that keep a region tag on every face.

Parts are built as tagged solids: every planar facet of an input carries a face id, the face
id maps to an electrode region, and manifold3d carries face ids through its booleans, so the
region of every output triangle is known exactly instead of being guessed from geometry.
Booleans run on ``Mesh64`` (double precision): trimesh's own route hands manifold3d float32
vertices, which is too coarse for 0.1 mm walls on parts centimetres long.
"""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np
import trimesh

from ipmcfab.errors import MeshError

__all__ = ["TaggedSolid", "band", "box", "union", "difference", "to_trimesh"]


@dataclass(frozen=True)
class TaggedSolid:
    """A manifold solid plus the region of each face id it may contain.

    manifold : the solid (mm).
    region_of_id : mapping face id -> region index, for every id used in the inputs.
    """

    manifold: manifold3d.Manifold
    region_of_id: dict[int, int]


def _manifold(vertices: np.ndarray, faces: np.ndarray, face_id: np.ndarray) -> manifold3d.Manifold:
    mesh = manifold3d.Mesh64(
        vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
        tri_verts=np.ascontiguousarray(faces, dtype=np.uint64),
        face_id=np.ascontiguousarray(face_id, dtype=np.uint64),
    )
    solid = manifold3d.Manifold(mesh)
    if solid.status() != manifold3d.Error.NoError or solid.is_empty():
        raise MeshError(f"internal geometry is not a closed solid ({solid.status()})")
    return solid


def band(
    outer_xy: np.ndarray,
    inner_xy: np.ndarray,
    height_mm: float,
    outer_region: np.ndarray,
    inner_region: np.ndarray,
    closed: bool,
    first_id: int,
    none_region: int = 0,
) -> TaggedSolid:
    """Extrude the strip between two paired polylines from z=0 to z=height.

    outer_xy, inner_xy : (n, 2) float mm, counter-clockwise, vertex i of one facing vertex i of
        the other (each cap quad joins outer i, i+1 and inner i+1, i).
    outer_region, inner_region : (m,) int region of each lateral facet (m = n if closed else n-1).
    closed : True for a ring; False for an open arc, whose two ends are closed by flat faces.
    first_id : first face id to use; ids first_id .. first_id + 4m + 1 are taken.
    Returns the tagged solid; caps and ends are ``none_region``.
    """
    outer_xy = np.asarray(outer_xy, dtype=float)
    inner_xy = np.asarray(inner_xy, dtype=float)
    n = len(outer_xy)
    if outer_xy.shape != (n, 2) or inner_xy.shape != (n, 2):
        raise ValueError("outer_xy and inner_xy must both be (n, 2)")
    i = np.arange(n if closed else n - 1)
    j = (i + 1) % n
    m = len(i)
    if outer_region.shape != (m,) or inner_region.shape != (m,):
        raise ValueError(f"outer_region and inner_region must be ({m},)")
    zeros, tops = np.zeros((n, 1)), np.full((n, 1), float(height_mm))
    # vertex blocks: outer bottom, outer top, inner bottom, inner top
    vertices = np.vstack(
        [
            np.hstack([outer_xy, zeros]),
            np.hstack([outer_xy, tops]),
            np.hstack([inner_xy, zeros]),
            np.hstack([inner_xy, tops]),
        ]
    )
    ob, ot, ib, it = i, i + n, i + 2 * n, i + 3 * n
    jb, jt, kb, kt = j, j + n, j + 2 * n, j + 3 * n
    quads = [
        np.stack([ob, jb, jt, ot], axis=1),  # outer lateral, facing out
        np.stack([kb, ib, it, kt], axis=1),  # inner lateral, facing the hollow
        np.stack([ob, ib, kb, jb], axis=1),  # bottom cap, facing -z
        np.stack([ot, jt, kt, it], axis=1),  # top cap, facing +z
    ]
    ids = [first_id + 4 * i + k for k in range(4)]
    regions = [outer_region, inner_region, np.full(m, none_region), np.full(m, none_region)]
    if not closed:
        last = n - 1
        start = np.array([[0, n, 3 * n, 2 * n]])  # end at vertex 0, facing backwards
        end = np.array([[last, last + 2 * n, last + 3 * n, last + n]])
        quads += [start, end]
        ids += [np.array([first_id + 4 * m]), np.array([first_id + 4 * m + 1])]
        regions += [np.array([none_region]), np.array([none_region])]
    quad = np.vstack(quads)
    quad_id = np.concatenate(ids)
    faces = np.vstack([quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]])
    face_id = np.concatenate([quad_id, quad_id])
    region_of_id = dict(zip(quad_id.tolist(), np.concatenate(regions).tolist(), strict=True))
    return TaggedSolid(_manifold(vertices, faces, face_id), region_of_id)


def box(lower: np.ndarray, upper: np.ndarray, face_id: int, region: int = 0) -> TaggedSolid:
    """An axis-aligned box from ``lower`` (3,) to ``upper`` (3,) mm, all faces one id."""
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if np.any(upper <= lower):
        raise ValueError("box upper corner must exceed the lower corner on every axis")
    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float)
    vertices = lower + corners * (upper - lower)
    quads = np.array(
        [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    )
    faces = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return TaggedSolid(_manifold(vertices, faces, np.full(12, face_id)), {face_id: region})


def union(*solids: TaggedSolid) -> TaggedSolid:
    """Boolean union of tagged solids (face ids must not collide)."""
    result = manifold3d.Manifold.batch_boolean([s.manifold for s in solids], manifold3d.OpType.Add)
    return TaggedSolid(result, _merge_ids(solids))


def difference(base: TaggedSolid, *tools: TaggedSolid) -> TaggedSolid:
    """``base`` minus every tool; the cut faces keep the tools' regions."""
    result = base.manifold
    for tool in tools:
        result = result - tool.manifold
    return TaggedSolid(result, _merge_ids((base, *tools)))


def _merge_ids(solids: tuple[TaggedSolid, ...]) -> dict[int, int]:
    merged: dict[int, int] = {}
    for solid in solids:
        clash = merged.keys() & solid.region_of_id.keys()
        if clash:
            raise ValueError(f"face ids used twice: {sorted(clash)[:5]}")
        merged.update(solid.region_of_id)
    return merged


def to_trimesh(solid: TaggedSolid) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Convert to a trimesh (mm) and the region index of each face, (n_faces,) int."""
    mesh64 = solid.manifold.to_mesh64()
    vertices = np.asarray(mesh64.vert_properties, dtype=float)[:, :3]
    faces = np.asarray(mesh64.tri_verts, dtype=np.int64)
    face_id = np.asarray(mesh64.face_id, dtype=np.int64)
    lookup = np.zeros(max(solid.region_of_id) + 1, dtype=np.int64)
    keys = np.fromiter(solid.region_of_id.keys(), dtype=np.int64)
    lookup[keys] = np.fromiter(solid.region_of_id.values(), dtype=np.int64)
    if face_id.size and (face_id.max() >= len(lookup) or face_id.min() < 0):
        raise MeshError("internal geometry lost its face tags in a boolean")
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    return mesh, lookup[face_id]
