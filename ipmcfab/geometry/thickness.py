"""Wall thickness measured from a mesh: a ray from each face centroid along the inward normal.

The thickness at a face is the distance to the first other face the inward ray meets. For a
uniform wall between a curve and its offset this is the wall itself (to second order in the
facet angle), whatever the spec said. Candidate triangles come from k-d trees over triangle
centroids, one per size class (so that a few large triangles do not widen every search), and
the search radius grows until every ray has hit something; the hit test is a vectorised
Moller-Trumbore. No ray-tracing library is needed.
"""

from __future__ import annotations

import itertools

import numpy as np
import trimesh
from scipy.spatial import cKDTree

__all__ = ["face_thickness_mm", "ray_hits"]

#: Barycentric slack so that rays through shared edges still count as hits.
_EDGE_SLACK = 1e-9


def ray_hits(
    origins: np.ndarray,
    directions: np.ndarray,
    triangles: np.ndarray,
    ray_index: np.ndarray,
    tri_index: np.ndarray,
) -> np.ndarray:
    """Distance along each (ray, triangle) candidate pair, ``inf`` where the ray misses.

    origins, directions : (r, 3) float, unit directions; triangles : (f, 3, 3) float.
    ray_index, tri_index : (k,) int candidate pairs. Returns (k,) float distances (mm).
    """
    o, d = origins[ray_index], directions[ray_index]
    v0 = triangles[tri_index, 0]
    e1 = triangles[tri_index, 1] - v0
    e2 = triangles[tri_index, 2] - v0
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    tvec = o - v0
    u = np.einsum("ij,ij->i", tvec, p) * inv
    q = np.cross(tvec, e1)
    v = np.einsum("ij,ij->i", d, q) * inv
    s = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= -_EDGE_SLACK) & (v >= -_EDGE_SLACK) & (u + v <= 1 + _EDGE_SLACK)
    return np.where(hit, s, np.inf)


def face_thickness_mm(mesh: trimesh.Trimesh, faces: np.ndarray | None = None) -> np.ndarray:
    """Thickness (mm) under each face: distance along the inward normal to the next face.

    mesh : watertight, consistently wound (outward normals) trimesh, mm.
    faces : (k,) int face indices to measure; all faces when None.
    Returns (k,) float; ``inf`` where a ray leaves the mesh without a hit (an open mesh).
    """
    triangles = np.asarray(mesh.triangles, dtype=float)
    if faces is None:
        faces = np.arange(len(triangles))
    faces = np.asarray(faces, dtype=np.int64)
    origins = triangles[faces].mean(axis=1)
    directions = -np.asarray(mesh.face_normals, dtype=float)[faces]
    result = np.full(len(faces), np.inf)
    if not len(faces):
        return result
    centroids = triangles.mean(axis=1)
    radius = np.linalg.norm(triangles - centroids[:, None, :], axis=2).max(axis=1)
    classes = _size_classes(radius)
    trees = [(cKDTree(centroids[idx]), idx, float(radius[idx].max())) for idx in classes]
    extent = float(np.linalg.norm(mesh.extents))
    min_hit = 1e-7 * max(extent, 1e-9)
    reach = max(4 * float(np.median(radius)), 1e-6)
    active = np.arange(len(faces))
    while active.size:
        best = np.full(active.size, np.inf)
        for tree, idx, r_max in trees:
            centres = origins[active] + directions[active] * (reach / 2)
            lists = tree.query_ball_point(centres, reach / 2 + r_max)
            counts = np.fromiter((len(c) for c in lists), dtype=np.int64, count=len(lists))
            if not counts.sum():
                continue
            ray = np.repeat(np.arange(active.size), counts)
            local = np.fromiter(itertools.chain.from_iterable(lists), dtype=np.int64)
            tri = idx[local]
            dist = ray_hits(origins[active], directions[active], triangles, ray, tri)
            dist[(tri == faces[active][ray]) | (dist <= min_hit)] = np.inf
            np.minimum.at(best, ray, dist)
        done = best <= reach
        result[active[done]] = best[done]
        active = active[~done]
        if reach > 2 * extent:
            break
        reach *= 4
    return result


def _size_classes(radius: np.ndarray) -> list[np.ndarray]:
    """Split triangle indices into groups whose bounding radii are within a factor 4."""
    smallest = max(float(radius.min()), 1e-12)
    level = np.floor(np.log(np.maximum(radius, smallest) / smallest) / np.log(4.0)).astype(int)
    return [np.flatnonzero(level == k) for k in np.unique(level)]
