"""Exact point-to-surface distance on a triangle mesh, without a spatial index library.

The surface is covered by sample points so that every point of every triangle lies within
``cover_mm`` of a sample of the same triangle. For a query point q, the nearest sample gives an
upper bound u on the distance; the nearest triangle's closest point c then lies within u of q,
and a sample of that triangle lies within ``cover_mm`` of c, so every sample within
u + cover_mm of q names a candidate triangle and the true nearest triangle is among them. The
candidates are then measured exactly (closest point on a triangle, Ericson 2005, as
implemented in ``trimesh.triangles.closest_point``). The answer is exact for any cover size;
the cover only sets the speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

__all__ = ["SurfaceDistance", "NearestSurface", "covering_samples"]


@dataclass(frozen=True)
class NearestSurface:
    """Nearest surface points of a batch of queries.

    distance_mm : (n,) float, distance from each query to the surface.
    point_mm : (n, 3) float, the closest surface point.
    face : (n,) int, the triangle that point lies on.
    """

    distance_mm: np.ndarray
    point_mm: np.ndarray
    face: np.ndarray


def covering_samples(triangles: np.ndarray, spacing_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample every triangle on a lattice along its two shorter edges.

    triangles : (m, 3, 3) float, vertices in mm.
    spacing_mm : lattice step along each edge; every point of a triangle is then within
        2 * spacing_mm of one of its own samples (a triangle smaller than the step gets its
        centroid only).
    Returns (points (k, 3) float mm, face (k,) int) with the triangle of each sample.
    """
    if triangles.ndim != 3 or triangles.shape[1:] != (3, 3):
        raise ValueError("triangles must be (m, 3, 3)")
    if spacing_mm <= 0:
        raise ValueError("spacing_mm must be positive")
    # Put the vertex opposite the longest edge first, so the lattice runs along the two
    # shorter edges and a sliver gets few samples.
    edges = np.linalg.norm(np.roll(triangles, -1, axis=1) - triangles, axis=2)
    opposite = (np.argmax(edges, axis=1) + 2) % 3
    rows = np.arange(len(triangles))[:, None]
    order = (opposite[:, None] + np.arange(3)[None, :]) % 3
    tri = triangles[rows, order]
    origin, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    n1 = np.maximum(1, np.ceil(np.linalg.norm(e1, axis=1) / spacing_mm)).astype(np.int64)
    n2 = np.maximum(1, np.ceil(np.linalg.norm(e2, axis=1) / spacing_mm)).astype(np.int64)
    # A triangle whose short edges are both within the spacing gets one sample, its centroid:
    # every point of it is then within its longest edge (<= 2 * spacing) of that sample, and
    # a finely tessellated surface does not get three samples per triangle.
    small = (n1 == 1) & (n2 == 1)
    counts = np.where(small, 0, (n1 + 1) * (n2 + 1))
    face = np.repeat(np.arange(len(tri)), counts)
    start = np.repeat(np.cumsum(counts) - counts, counts)
    k = np.arange(counts.sum()) - start
    i = k // (n2[face] + 1)
    j = k % (n2[face] + 1)
    u = i / n1[face]
    v = j / n2[face]
    keep = u + v <= 1.0 + 1e-12
    face, u, v = face[keep], u[keep], v[keep]
    points = origin[face] + u[:, None] * e1[face] + v[:, None] * e2[face]
    tiny = np.flatnonzero(small)
    points = np.vstack([points, triangles[tiny].mean(axis=1)])
    face = np.concatenate([face, tiny])
    return points, face


class SurfaceDistance:
    """Exact unsigned distance from points to a mesh's surface.

    mesh : trimesh in mm (any triangle soup works; the answer does not need watertightness).
    target_samples : about how many cover samples to use; only the speed depends on it.
    """

    def __init__(self, mesh: trimesh.Trimesh, target_samples: int = 20000) -> None:
        self._triangles = np.asarray(mesh.triangles, dtype=np.float64)
        area = float(mesh.area)
        # About four samples per triangle, at most target_samples: a coarse mesh needs few,
        # and few samples keep a crowded k-nearest query (a sphere's centre) cheap.
        wanted = min(target_samples, 4 * len(self._triangles) + 1000)
        spacing = max(np.sqrt(area / wanted), 1e-6)
        points, face = covering_samples(self._triangles, spacing)
        self.cover_mm = 2.0 * spacing
        self._samples = points
        self._sample_face = face
        self._tree = cKDTree(points)
        self._brute_faces = 256

    def nearest(self, points: np.ndarray) -> NearestSurface:
        """Return the nearest surface point of each query.

        points : (n, 3) float, mm.
        """
        q = np.asarray(points, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 3:
            raise ValueError("points must be (n, 3)")
        n = len(q)
        dist = np.full(n, np.inf)
        closest = np.zeros((n, 3))
        face = np.zeros(n, dtype=np.int64)
        pending = np.arange(n)
        n_samples = len(self._samples)
        k = min(128, n_samples)
        n_faces = len(self._triangles)
        if k < n_faces:
            sample_dist, sample = self._tree.query(q, k=k)
            faces = np.sort(self._sample_face[sample.reshape(n, k)], axis=1)
            fresh = np.ones_like(faces, dtype=bool)
            fresh[:, 1:] = faces[:, 1:] != faces[:, :-1]
            row, col = np.nonzero(fresh)
            self._update(q, row, faces[row, col], dist, closest, face)
            # A triangle none of whose samples is among the k nearest is at least
            # (k-th sample distance - cover) away: if that is no closer, the search is done.
            bound = sample_dist.reshape(n, k)[:, -1] - self.cover_mm
            pending = pending[bound < dist]
        if len(pending) and n_faces > self._brute_faces:
            # Crowded neighbourhoods (the axis of a rod): every sample within the best
            # distance so far plus the cover names a candidate, and the nearest is among them.
            # Where that is more samples than triangles, measuring every triangle is cheaper.
            radius = dist[pending] + self.cover_mm
            count = self._tree.query_ball_point(q[pending], r=radius, return_length=True)
            ball = count <= 2 * n_faces
            crowded, pending, radius = pending[~ball], pending[ball], radius[ball]
            hits = self._tree.query_ball_point(q[pending], r=radius)
            lengths = np.fromiter((len(h) for h in hits), dtype=np.int64, count=len(pending))
            sample = np.fromiter(
                (s for h in hits for s in h), dtype=np.int64, count=int(lengths.sum())
            )
            owner = np.repeat(pending, lengths)
            pair = np.unique(owner * n_faces + self._sample_face[sample])
            self._update(q, pair // n_faces, pair % n_faces, dist, closest, face)
            pending = crowded
        if len(pending):
            # Small meshes: measuring every triangle is the cheapest (the centre of a sphere
            # sees all of them at nearly the same distance).
            self._brute_force(q, pending, dist, closest, face)
        return NearestSurface(dist, closest, face)

    def _update(
        self,
        q: np.ndarray,
        owner: np.ndarray,
        faces: np.ndarray,
        dist: np.ndarray,
        closest: np.ndarray,
        face: np.ndarray,
    ) -> None:
        """Measure (owner, face) pairs exactly and keep each owner's nearest."""
        if len(owner) == 0:
            return
        point = trimesh.triangles.closest_point(self._triangles[faces], q[owner])
        d = np.linalg.norm(point - q[owner], axis=1)
        order = np.lexsort((d, owner))
        first = order[np.r_[True, owner[order][1:] != owner[order][:-1]]]
        better = d[first] < dist[owner[first]]
        first = first[better]
        dist[owner[first]] = d[first]
        closest[owner[first]] = point[first]
        face[owner[first]] = faces[first]

    def _brute_force(
        self,
        q: np.ndarray,
        pending: np.ndarray,
        dist: np.ndarray,
        closest: np.ndarray,
        face: np.ndarray,
    ) -> None:
        """Measure every triangle for queries whose neighbourhood is too crowded."""
        n_faces = len(self._triangles)
        per_chunk = max(1, 100_000 // n_faces)
        for start in range(0, len(pending), per_chunk):
            owner = pending[start : start + per_chunk]
            tri = np.broadcast_to(self._triangles, (len(owner), n_faces, 3, 3))
            pts = np.broadcast_to(q[owner][:, None, :], (len(owner), n_faces, 3))
            point = trimesh.triangles.closest_point(
                tri.reshape(-1, 3, 3), pts.reshape(-1, 3)
            ).reshape(len(owner), n_faces, 3)
            d = np.linalg.norm(point - q[owner][:, None, :], axis=2)
            best = np.argmin(d, axis=1)
            rows = np.arange(len(owner))
            dist[owner] = d[rows, best]
            closest[owner] = point[rows, best]
            face[owner] = best

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Return the (n,) distances (mm) from ``points`` (n, 3) to the surface."""
        return self.nearest(points).distance_mm
