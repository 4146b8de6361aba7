"""Wall thickness measured from a mesh: a ray from each face centroid along the inward normal.

The thickness at a face is the distance to the first other face the inward ray meets. For a
uniform wall between a curve and its offset this is the wall itself (to second order in the
facet angle), whatever the spec said. Candidate triangles come from a uniform grid of cells
(each triangle listed in the cells its grown bounding box touches), walked along all rays at
once in short stretches until every ray has hit something; the hit test is a vectorised
Moller-Trumbore. No ray-tracing library is needed.
"""

from __future__ import annotations

import numpy as np
import trimesh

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
    result = np.full(len(faces), np.inf)
    if not len(faces):
        return result
    origins = triangles[faces].mean(axis=1)
    directions = -np.asarray(mesh.face_normals, dtype=float)[faces]
    grid = _Grid(triangles)
    min_hit = 1e-7 * grid.extent
    steps_per_round = 8
    start = 0.0
    active = np.arange(len(faces))
    while active.size and start <= grid.extent:
        stop = start + steps_per_round * grid.step
        ray, tri = grid.candidates(origins[active], directions[active], start, stop)
        best = np.full(active.size, np.inf)
        if ray.size:
            dist = ray_hits(origins[active], directions[active], triangles, ray, tri)
            dist[(tri == faces[active][ray]) | (dist <= min_hit)] = np.inf
            np.minimum.at(best, ray, dist)
        done = best <= stop
        result[active[done]] = best[done]
        active = active[~done]
        start = stop
    return result


class _Grid:
    """Triangles binned in cubic cells by their bounding boxes grown by half a cell.

    A point sampled every quarter cell along a ray is then within half a cell, on each axis,
    of any point where the ray crosses a triangle, so that triangle is listed in the cell of a
    sample: the candidates found for a stretch of ray include every triangle it crosses.
    """

    def __init__(self, triangles: np.ndarray) -> None:
        lower, upper = triangles.min(axis=(0, 1)), triangles.max(axis=(0, 1))
        self.extent = float(np.linalg.norm(upper - lower)) or 1.0
        edges = np.linalg.norm(triangles - np.roll(triangles, 1, axis=1), axis=2)
        area = 0.5 * np.linalg.norm(
            np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1
        )
        narrow = 2 * area / np.maximum(edges.max(axis=1), 1e-300)
        # Cells about twice a typical facet's narrow side, but never more than ~200^3 of them.
        self.step = max(2 * float(np.median(narrow)), self.extent / 200, 1e-9)
        self.origin = lower - self.step
        self.shape = np.floor((upper - self.origin) / self.step).astype(np.int64) + 2
        lo = self._cell(triangles.min(axis=1) - self.step / 2)
        hi = self._cell(triangles.max(axis=1) + self.step / 2)
        span = hi - lo + 1
        counts = span.prod(axis=1)
        owner = np.repeat(np.arange(len(triangles)), counts)
        local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        sy, sz = span[owner, 1], span[owner, 2]
        cell = lo[owner] + np.stack([local // (sy * sz), (local // sz) % sy, local % sz], axis=1)
        keys = self._key(cell)
        order = np.argsort(keys, kind="stable")
        self.keys, self.owner = keys[order], owner[order]

    def _cell(self, points: np.ndarray) -> np.ndarray:
        cell = np.floor((points - self.origin) / self.step).astype(np.int64)
        return np.clip(cell, 0, self.shape - 1)

    def _key(self, cell: np.ndarray) -> np.ndarray:
        return (cell[:, 0] * self.shape[1] + cell[:, 1]) * self.shape[2] + cell[:, 2]

    def candidates(
        self, origins: np.ndarray, directions: np.ndarray, start: float, stop: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(ray, triangle) index pairs for the stretch [start, stop] of every ray."""
        s = np.arange(start, stop + self.step / 4, self.step / 4)
        points = origins[:, None, :] + directions[:, None, :] * s[None, :, None]
        ray = np.repeat(np.arange(len(origins)), len(s))
        keys = self._key(self._cell(points.reshape(-1, 3)))
        pairs = np.unique(ray * (self.keys.max(initial=0) + 1) + keys)
        ray, keys = pairs // (self.keys.max(initial=0) + 1), pairs % (self.keys.max(initial=0) + 1)
        first = np.searchsorted(self.keys, keys, side="left")
        last = np.searchsorted(self.keys, keys, side="right")
        counts = last - first
        ray = np.repeat(ray, counts)
        slot = np.repeat(first - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        tri = self.owner[slot]
        unique = np.unique(ray * len(self.owner) + tri)
        return unique // len(self.owner), unique % len(self.owner)
