"""Hydrolysis penetration depth: the radius of the largest ball inside the part.

Every surface is wetted, so the last point to convert is the interior point farthest from
its nearest surface, and the depth the front must reach is that distance: the radius of the
largest inscribed ball (t/2 for a plate, R for a sphere, wall/2 for a tube).

Method: shrinking balls (Ma, Bae, Choi, Rossignac 2012). From many surface points p with
inward normal -n, the largest empty ball tangent at p has its centre on p - r n; start from
an r that is too large and shrink it to the ball through the surface point nearest its centre
until the centre's distance to the surface equals r. The best balls are then polished by a
compass search that moves the centre to increase its distance to the surface (the distance
is 1-Lipschitz, so a step shorter than the current radius never leaves the part). All
distances are exact point-to-triangle distances (:mod:`ipmcfab.process.distance`).
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from ipmcfab.errors import MeshError
from ipmcfab.process.distance import SurfaceDistance
from ipmcfab.progress import ProgressCallback, report

__all__ = ["PenetrationDepth", "penetration_depth"]

_DIRECTIONS = np.array(
    [d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(d)], dtype=np.float64
)


@dataclass(frozen=True)
class PenetrationDepth:
    """The deepest interior point of a part.

    depth_mm : distance from the deepest point to its nearest surface (mm).
    deepest_point_mm : (3,) its position in the part's frame (mm).
    nearest_surface_mm : (3,) the surface point it is nearest to (mm).
    tolerance_mm : step of the last polishing pass; the search stops when the step is below
        it, so the depth is resolved to about this size.
    seeds : number of surface points the search started from.
    """

    depth_mm: float
    deepest_point_mm: tuple[float, float, float]
    nearest_surface_mm: tuple[float, float, float]
    tolerance_mm: float
    seeds: int


def _check_solid(mesh: trimesh.Trimesh) -> np.ndarray:
    if len(mesh.faces) == 0:
        raise MeshError("mesh has no faces: nothing to hydrolyse")
    if not mesh.is_watertight:
        raise MeshError(
            "mesh is not watertight: the depth to the nearest wetted surface needs a closed "
            "solid; repair it (for example with 'ipmcfab shape' or a mesh repair tool)"
        )
    normals = np.asarray(mesh.face_normals, dtype=np.float64)
    return normals if mesh.volume > 0 else -normals


def _seeds(
    mesh: trimesh.Trimesh, normals: np.ndarray, n_seeds: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Surface points (face centroids plus area-weighted random points) and their normals."""
    triangles = np.asarray(mesh.triangles, dtype=np.float64)
    area = np.asarray(mesh.area_faces, dtype=np.float64)
    faces = np.arange(len(triangles))
    if len(faces) > n_seeds:
        faces = rng.choice(len(triangles), size=n_seeds, replace=False, p=area / area.sum())
    picked = rng.choice(len(triangles), size=n_seeds, p=area / area.sum())
    bary = rng.dirichlet(np.ones(3), size=n_seeds)
    random_points = np.einsum("ij,ijk->ik", bary, triangles[picked])
    points = np.vstack([triangles[faces].mean(axis=1), random_points])
    return points, np.vstack([normals[faces], normals[picked]])


def _seeds_near(
    mesh: trimesh.Trimesh,
    normals: np.ndarray,
    around: np.ndarray,
    radius_mm: float,
    count: int,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Random surface points on the faces whose centroid is within radius_mm of ``around``."""
    centroids = np.asarray(mesh.triangles_center)
    hits = cKDTree(centroids).query_ball_point(around, r=radius_mm)
    faces = np.unique(np.fromiter((f for h in hits for f in h), dtype=np.int64))
    if len(faces) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    area = np.asarray(mesh.area_faces)[faces]
    picked = faces[rng.choice(len(faces), size=count, p=area / area.sum())]
    bary = rng.dirichlet(np.ones(3), size=count)
    points = np.einsum("ij,ijk->ik", bary, np.asarray(mesh.triangles)[picked])
    return points, normals[picked]


def _shrink_balls(
    surface: SurfaceDistance,
    p: np.ndarray,
    n: np.ndarray,
    r0: float,
    iterations: int,
    settle: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Radius (k,) of the largest empty ball tangent at each p; 0 where it did not settle."""
    r = np.full(len(p), r0)
    settled = np.zeros(len(p), dtype=bool)
    for _ in range(iterations):
        todo = np.flatnonzero(~settled)
        if len(todo) == 0:
            break
        centre = p[todo] - r[todo, None] * n[todo]
        near = surface.nearest(centre)
        ok = near.distance_mm >= r[todo] * (1 - settle)
        settled[todo[ok]] = True
        # r only shrinks, so a ball already smaller than the best settled one cannot win.
        best = float(r[settled].max()) if settled.any() else 0.0
        w = p[todo] - near.point_mm
        lever = 2.0 * np.einsum("ij,ij->i", w, n[todo])
        with np.errstate(divide="ignore", invalid="ignore"):
            shrunk = np.where(lever > 0, np.einsum("ij,ij->i", w, w) / lever, 0.0)
        r[todo] = np.where(ok, r[todo], np.minimum(shrunk, r[todo] * (1 - 1e-9)))
        lost = todo[~ok & (r[todo] < best)]
        r[lost] = 0.0
        settled[lost] = True
    r = np.where(settled, r, 0.0)
    return r, p - r[:, None] * n


def _polish(
    surface: SurfaceDistance, centres: np.ndarray, depth: np.ndarray, rel_tol: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Compass search on the distance field from each centre (k, 3); returns the best.

    A centre stops once its step is below the target; only the others are measured.
    """
    centres, depth = centres.copy(), depth.copy()
    step = 0.25 * depth
    unit = _DIRECTIONS / np.linalg.norm(_DIRECTIONS, axis=1)[:, None]
    target = rel_tol * float(depth.max())
    while True:
        live = np.flatnonzero(step > target)
        if len(live) == 0:
            break
        trial = centres[live, None, :] + step[live, None, None] * unit[None, :, :]
        d = surface.distance(trial.reshape(-1, 3)).reshape(len(live), len(unit))
        best = np.argmax(d, axis=1)
        rows = np.arange(len(live))
        gain = d[rows, best] > depth[live]
        centres[live[gain]] = trial[rows[gain], best[gain]]
        depth[live[gain]] = d[rows[gain], best[gain]]
        step[live[~gain]] *= 0.5
    return centres, depth, target


def _distinct_best(centres: np.ndarray, radius: np.ndarray, keep: int) -> np.ndarray:
    """Indices of up to ``keep`` large balls spread over the part (farthest-point order).

    The largest ball comes first; each next one is, among the balls within 20 % of the
    largest, the one farthest from those already chosen. A plateau of equal balls (under a
    flat face) then cannot crowd out a slightly smaller ball elsewhere that polishes higher.
    """
    order = np.flatnonzero(radius >= 0.8 * radius.max())
    order = order[np.argsort(radius[order])[::-1]][: 50 * keep]
    chosen = [0]
    gap = np.linalg.norm(centres[order] - centres[order[0]], axis=1)
    while len(chosen) < min(keep, len(order)):
        nxt = int(np.argmax(gap))
        if gap[nxt] <= 0.05 * radius[order[0]]:
            break
        chosen.append(nxt)
        gap = np.minimum(gap, np.linalg.norm(centres[order] - centres[order[nxt]], axis=1))
    return order[chosen]


#: Results by mesh content and search settings: a protocol, its JSON and its drawing of the
#: same part ask for the same depth, which is deterministic for a given seed.
_CACHE: dict[tuple[str, int, float, int, int], PenetrationDepth] = {}
_CACHE_SIZE = 64


def _mesh_key(mesh: trimesh.Trimesh) -> str:
    digest = hashlib.sha1(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    return digest.hexdigest()


def penetration_depth(
    mesh: trimesh.Trimesh,
    n_seeds: int = 150,
    rel_tol: float = 2e-3,
    keep: int = 4,
    seed: int = 0,
    progress: ProgressCallback | None = None,
) -> PenetrationDepth:
    """Find the interior point farthest from the part's surface.

    mesh : closed (watertight) trimesh in mm; every surface is taken as wetted.
    n_seeds : surface points to grow balls from (plus as many face centroids).
    rel_tol : the polishing stops when its step is below rel_tol times the depth.
    keep : how many of the best balls are polished.
    seed : seed of the random surface points (same seed, same answer).
    Returns a :class:`PenetrationDepth`. Raises MeshError for an open or empty mesh.
    """
    key = (_mesh_key(mesh), n_seeds, rel_tol, keep, seed)
    if key in _CACHE:
        return _CACHE[key]
    normals = _check_solid(mesh)
    rng = np.random.default_rng(seed)
    report(progress, 0, 3, "seeding the surface")
    surface = SurfaceDistance(mesh)
    p, n = _seeds(mesh, normals, n_seeds, rng)
    extents = np.asarray(mesh.extents, dtype=np.float64)
    r0 = 0.5 * float(extents.min()) * (1 + 1e-6)
    report(progress, 1, 3, "shrinking balls")
    radius, centres = _shrink_balls(surface, p, n, r0, iterations=25, settle=1e-3)
    if not np.any(radius > 0):
        raise MeshError("no inscribed ball found: is the mesh a solid with outward normals?")
    # Second round: more seeds around where the best balls touch, so that a small peak of
    # the inscribed radius next to a wide plateau (a pocket floor) is not missed.
    best = _distinct_best(centres, radius, 2 * keep)
    p2, n2 = _seeds_near(mesh, normals, p[best], float(radius.max()), n_seeds, rng)
    r2, c2 = _shrink_balls(surface, p2, n2, r0, iterations=25, settle=1e-3)
    p, radius, centres = np.vstack([p, p2]), np.concatenate([radius, r2]), np.vstack([centres, c2])
    top = _distinct_best(centres, radius, keep)
    report(progress, 2, 3, "polishing the deepest point")
    # The ball centres are measured again: their exact distance is the certified depth.
    start = surface.nearest(centres[top])
    best_c, best_d, tol = _polish(surface, centres[top], start.distance_mm, rel_tol)
    i = int(np.argmax(best_d))
    near = surface.nearest(best_c[i : i + 1])
    report(progress, 3, 3, "done")
    result = PenetrationDepth(
        depth_mm=float(near.distance_mm[0]),
        deepest_point_mm=(float(best_c[i, 0]), float(best_c[i, 1]), float(best_c[i, 2])),
        nearest_surface_mm=tuple(float(x) for x in near.point_mm[0]),  # type: ignore[arg-type]
        tolerance_mm=tol,
        seeds=len(p),
    )
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = result
    return result
