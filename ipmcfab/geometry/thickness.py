"""Wall thickness measured from a mesh: a ray from each face centroid along the inward normal.

The thickness at a face is the distance to the first other face the inward ray meets. For a
uniform wall between a curve and its offset this is the wall itself (to second order in the
facet angle), whatever the spec said. Candidate triangles come from a uniform grid of cells
(each triangle listed in the cells its grown bounding box touches), walked along all rays at
once: in a cell near triangles a ray advances one cell and tests the triangles listed there,
in empty space it jumps by its chessboard distance to the nearest listed cell. The hit test is
a vectorised Moller-Trumbore. No ray-tracing library is needed.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.ndimage import distance_transform_cdt

__all__ = ["face_thickness_mm", "ray_hits"]

#: Upper bound on (cell, triangle) entries of the grid, to bound its memory.
_MAX_ENTRIES = 4_000_000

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
    nudge = 1e-7 * grid.step
    start = np.zeros(len(faces))
    active = np.arange(len(faces))
    while active.size:
        points = origins[active] + directions[active] * start[active, None]
        inside = grid.inside(points)
        active, points = active[inside], points[inside]  # a ray out of the grid hits nothing
        cells = grid.cell(points)
        clearance = grid.clearance[tuple(cells.T)]
        # Far from every triangle: jump over empty cells (safe by the chessboard metric).
        skip = clearance >= 2
        start[active[skip]] += (clearance[skip] - 1) * grid.step
        near, cells = active[~skip], cells[~skip]
        if near.size:
            stop = grid.exit_distance(origins[near], directions[near], cells)
            ray, tri = grid.in_cells(cells)
            best = np.full(near.size, np.inf)
            if ray.size:
                dist = ray_hits(origins[near], directions[near], triangles, ray, tri)
                dist[(tri == faces[near][ray]) | (dist <= min_hit)] = np.inf
                np.minimum.at(best, ray, dist)
            done = best <= stop + nudge
            result[near[done]] = best[done]
            start[near[~done]] = np.maximum(stop[~done], start[near[~done]]) + nudge
            near = near[~done]
        active = np.concatenate([active[skip], near])
    return result


class _Grid:
    """Triangles binned in cubic cells by their bounding boxes (a uniform grid).

    A ray walks the grid cell by cell (3-D DDA); every triangle it can cross inside a cell is
    listed in that cell, so the first hit found at or before the cell's exit is the first hit.
    """

    def __init__(self, triangles: np.ndarray) -> None:
        lower, upper = triangles.min(axis=(0, 1)), triangles.max(axis=(0, 1))
        self.extent = float(np.linalg.norm(upper - lower)) or 1.0
        edges = np.linalg.norm(triangles - np.roll(triangles, 1, axis=1), axis=2)
        # Cells about twice a typical facet's shortest edge, never more than ~128 per axis,
        # and coarser if the bounding boxes of large facets would fill too many cells.
        self.step = max(2 * float(np.median(edges.min(axis=1))), self.extent / 128, 1e-9)
        while True:
            self.origin = lower - self.step
            self.shape = np.floor((upper - self.origin) / self.step).astype(np.int64) + 2
            pad = 1e-6 * self.step
            lo = self.cell(triangles.min(axis=1) - pad)
            hi = self.cell(triangles.max(axis=1) + pad)
            span = hi - lo + 1
            counts = span.prod(axis=1)
            if counts.sum() <= max(_MAX_ENTRIES, 8 * len(triangles)):
                break
            self.step *= 1.5
        owner = np.repeat(np.arange(len(triangles)), counts)
        local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        sy, sz = span[owner, 1], span[owner, 2]
        cell = lo[owner] + np.stack([local // (sy * sz), (local // sz) % sy, local % sz], axis=1)
        keys = self._key(cell)
        order = np.argsort(keys, kind="stable")
        self.keys, self.owner = keys[order], owner[order]
        occupied = np.zeros(tuple(self.shape), dtype=bool)
        occupied[tuple(cell.T)] = True
        #: Chessboard distance (cells) from each cell to the nearest cell listing a triangle.
        self.clearance = distance_transform_cdt(~occupied, metric="chessboard").astype(np.int64)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: which points (n, 3) lie in the grid."""
        cell = np.floor((points - self.origin) / self.step)
        return np.all((cell >= 0) & (cell < self.shape), axis=1)

    def cell(self, points: np.ndarray) -> np.ndarray:
        """(n, 3) int cell of each point (n, 3), clipped to the grid."""
        cell = np.floor((points - self.origin) / self.step).astype(np.int64)
        return np.clip(cell, 0, self.shape - 1)

    def _key(self, cell: np.ndarray) -> np.ndarray:
        return (cell[:, 0] * self.shape[1] + cell[:, 1]) * self.shape[2] + cell[:, 2]

    def exit_distance(
        self, origins: np.ndarray, directions: np.ndarray, cells: np.ndarray
    ) -> np.ndarray:
        """(n,) distance along each ray to where it leaves its cell (n, 3)."""
        forward = directions > 0
        wall = self.origin + (cells + forward) * self.step
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(directions != 0, (wall - origins) / directions, np.inf)
        return np.asarray(t.min(axis=1))

    def in_cells(self, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ray, triangle) index pairs: every triangle listed in each ray's cell (n, 3)."""
        keys = self._key(cells)
        first = np.searchsorted(self.keys, keys, side="left")
        counts = np.searchsorted(self.keys, keys, side="right") - first
        ray = np.repeat(np.arange(len(cells)), counts)
        slot = np.repeat(first - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        return ray, self.owner[slot]
