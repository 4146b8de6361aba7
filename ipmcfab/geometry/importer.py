"""Bringing a user's mesh in: load STL/OBJ/PLY/3MF, repair what can be repaired, check it.

A 3MF with several build items (an assembly) is read as the union of its items. Repairs, in
order: merge duplicate vertices, drop degenerate and duplicate faces, fill small flat
holes (boundary loops of at most ``max_hole_edges`` edges lying in a plane, closed by a fan
around their centroid: the only surface that does not invent geometry), make the winding
consistent within each body, turn inside-out bodies right way out, and unite bodies that
overlap. A mesh that is still not a closed, consistently wound solid of positive volume, or
whose surface passes through itself, is refused with a :class:`~ipmcfab.errors.MeshError` that
says what is wrong. A repair that changes the geometry (not a merge of duplicate vertices) is
reported in one warning line, :class:`~ipmcfab.errors.RepairWarning`, that says what changed
and the volume before and after; it is also ``Part.info["repair_warning"]``.

trimesh's hole filling and winding repair need networkx, which ipmcfab does not depend on, so
both are done here with numpy and scipy's sparse graph routines.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import manifold3d
import numpy as np
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from ipmcfab.errors import MeshError, RepairWarning
from ipmcfab.geometry.part import UNPLATED, ElectrodeRegion, Part
from ipmcfab.geometry.threemf import read_threemf
from ipmcfab.io import input_file

__all__ = [
    "MESH_SUFFIXES",
    "import_mesh",
    "load_mesh_file",
    "repair_mesh",
    "RepairLog",
    "FLAT_HOLE_TOLERANCE",
    "SELF_INTERSECTION_SAMPLES",
    "repair_warning",
]

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".3mf")

#: Largest distance of a hole's edge loop from its best-fit plane, as a fraction of the loop's
#: size, for the hole to count as flat. Chosen: 1e-6 is float32 STL rounding with a margin; a
#: loop that leaves its plane by more bounds no surface we can rebuild without inventing one.
FLAT_HOLE_TOLERANCE = 1e-6
#: Faces sampled for the self-intersection test (winding number just inside each, which is 1
#: for a solid whose surface does not pass through itself). Chosen: 64 keeps the test near a
#: second at 80k faces (1.1 s measured); an intersection that touches fewer than ~1/64 of the
#: faces can escape it.
SELF_INTERSECTION_SAMPLES = 64


class RepairLog(list[str]):
    """The repairs made to a mesh, one sentence each; ``changed`` when the geometry changed."""

    changed: bool = False

    def add(self, sentence: str, changed: bool = True) -> None:
        """Record a repair; ``changed`` is False for one that leaves the surface as it was."""
        self.append(sentence)
        self.changed = self.changed or changed


def _may_be_stl(path: Path) -> bool:
    """Whether ``path`` can hold an STL mesh: a binary one (its size is what the triangle count
    after its 80-byte header says) or a text one (it begins with ``solid``).

    Decided here, not left to trimesh: for bytes that are neither, trimesh guesses a text
    encoding with an optional module, and what it then says depends on whether that module
    is installed.
    """
    with path.open("rb") as f:
        head = f.read(84)
    if len(head) == 84 and path.stat().st_size == 84 + 50 * int.from_bytes(head[80:], "little"):
        return True
    return head.lstrip()[:5].lower() == b"solid"


def load_mesh_file(path: str | Path) -> trimesh.Trimesh:
    """Read a mesh file as one trimesh (mm), faces in file order, nothing merged yet."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise MeshError(
            f"{path}: unsupported mesh format {suffix!r}: use {', '.join(MESH_SUFFIXES)}"
        )
    input_file(path, "mesh file", MeshError)
    if suffix == ".stl" and not _may_be_stl(path):
        raise MeshError(
            f"{path}: not a readable STL file (neither a binary nor a text mesh): re-export it "
            "from the CAD program"
        )
    if suffix == ".3mf":
        mesh = _join_items([mesh for _, mesh in read_threemf(path)], path)
    else:
        try:
            loaded = trimesh.load(path, file_type=suffix[1:], force="mesh", process=False)
        except ImportError as exc:
            # trimesh falls back to guessing a text encoding (an optional module) only for
            # bytes that are neither a binary nor a text mesh: say that, not the module name.
            raise MeshError(
                f"{path}: not a readable {suffix[1:].upper()} file (neither a binary nor a "
                "text mesh): re-export it from the CAD program"
            ) from exc
        except Exception as exc:  # trimesh raises many types for a corrupt file
            raise MeshError(f"{path}: cannot read {suffix[1:].upper()}: {exc}") from exc
        if not isinstance(loaded, trimesh.Trimesh):
            raise MeshError(f"{path}: holds no triangle mesh")
        mesh = loaded
    if len(mesh.faces) == 0:
        raise MeshError(f"{path}: the mesh has no triangles")
    if not np.isfinite(mesh.vertices).all():
        raise MeshError(f"{path}: the mesh has NaN or infinite vertex coordinates")
    return mesh


def _join_items(items: list[trimesh.Trimesh], path: Path) -> trimesh.Trimesh:
    """One mesh from a 3MF's build items: their union when each is a closed solid.

    Items of an assembly touch and overlap (press fits, abutting blocks); concatenating them
    would leave shared and crossing faces, so solids are united (manifold3d, double precision).
    """
    if len(items) == 1:
        return items[0]
    solids = []
    for item in items:
        welded = item.copy()
        welded.merge_vertices()
        solid = manifold3d.Manifold(
            manifold3d.Mesh64(
                vert_properties=np.ascontiguousarray(welded.vertices, dtype=np.float64),
                tri_verts=np.ascontiguousarray(welded.faces, dtype=np.uint64),
            )
        )
        if solid.status() != manifold3d.Error.NoError or solid.is_empty():
            joined = trimesh.util.concatenate(items)
            if not isinstance(joined, trimesh.Trimesh):
                raise MeshError(f"{path}: holds no triangle mesh")
            return joined
        solids.append(solid)
    union = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add).to_mesh64()
    return trimesh.Trimesh(
        np.asarray(union.vert_properties, dtype=float)[:, :3],
        np.asarray(union.tri_verts, dtype=np.int64),
        process=False,
    )


def _off_plane(points: np.ndarray) -> float:
    """Largest distance of ``points`` from their best-fit plane, over the loop's size."""
    centred = points - points.mean(axis=0)
    size = float(np.ptp(points, axis=0).max())
    if size == 0:
        return 0.0
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    return float(np.abs(centred @ normal).max()) / size


def _fill_small_holes(
    mesh: trimesh.Trimesh, max_hole_edges: int, source: str
) -> tuple[trimesh.Trimesh, int]:
    """Close flat boundary loops of at most ``max_hole_edges`` edges; return mesh and count.

    Raises:
        MeshError: a small hole is not flat: any patch would invent a surface.
    """
    faces = np.asarray(mesh.faces)
    directed = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = np.sort(directed, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = directed[counts[inverse.ravel()] == 1]
    if not len(boundary):
        return mesh, 0
    following = dict(zip(boundary[:, 0].tolist(), boundary[:, 1].tolist(), strict=False))
    if len(following) != len(boundary):  # a vertex starts two open edges: not a simple hole
        return mesh, 0
    vertices = [np.asarray(mesh.vertices)]
    new_faces = [faces]
    seen: set[int] = set()
    filled = 0
    next_vertex = len(mesh.vertices)
    for start in following:
        if start in seen:
            continue
        loop = [start]
        seen.add(start)
        while following.get(loop[-1], start) != start and len(loop) <= max_hole_edges:
            nxt = following.get(loop[-1])
            if nxt is None or nxt in seen:
                break
            loop.append(nxt)
            seen.add(nxt)
        if following.get(loop[-1]) != start or len(loop) > max_hole_edges:
            continue
        ring = np.array(loop)
        off = _off_plane(np.asarray(mesh.vertices)[ring])
        if off > FLAT_HOLE_TOLERANCE:
            raise MeshError(
                f"{source}: mesh has a hole of {len(ring)} edges that is not flat (its edges "
                f"leave their plane by {100 * off:.3g} % of its size): closing it would invent "
                "a surface; close it in a mesh editor"
            )
        centre = np.asarray(mesh.vertices)[ring].mean(axis=0)
        vertices.append(centre[None, :])
        # The hole's edges run u -> v in their faces; the patch must run v -> u.
        new_faces.append(np.stack([np.roll(ring, -1), ring, np.full(len(ring), next_vertex)], 1))
        next_vertex += 1
        filled += 1
    if not filled:
        return mesh, 0
    patched = trimesh.Trimesh(np.vstack(vertices), np.vstack(new_faces), process=False)
    return patched, filled


def _fix_winding(mesh: trimesh.Trimesh) -> int:
    """Flip faces so neighbours agree on orientation; return the number flipped."""
    adjacency = np.asarray(mesh.face_adjacency)
    if not len(adjacency):
        return 0
    edges = np.asarray(mesh.face_adjacency_edges)
    faces = np.asarray(mesh.faces)

    def runs_forward(face: np.ndarray) -> np.ndarray:
        tri = faces[face]
        nxt = np.roll(tri, -1, axis=1)
        return ((tri == edges[:, [0]]) & (nxt == edges[:, [1]])).any(axis=1)

    # Neighbours are consistent when they traverse their shared edge in opposite directions.
    flip_needed = runs_forward(adjacency[:, 0]) == runs_forward(adjacency[:, 1])
    n = len(faces)
    graph = coo_matrix(
        (flip_needed.astype(np.int8) + 1, (adjacency[:, 0], adjacency[:, 1])), shape=(n, n)
    ).tocsr()
    graph = (graph + graph.T).tocsr()
    _, labels = connected_components(graph, directed=False)
    parity = [False] * n
    for label in np.unique(labels):
        root = int(np.flatnonzero(labels == label)[0])
        order, pred = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        children = order[1:]
        parents = pred[children]
        # A face flips relative to its BFS parent when the edge between them says so.
        edge_flip = (np.asarray(graph[parents, children]).ravel() == 2).tolist()
        for node, parent, flip in zip(children.tolist(), parents.tolist(), edge_flip, strict=True):
            parity[node] = parity[parent] ^ flip
    flip_mask = np.array(parity, dtype=bool)
    if flip_mask.any():
        flipped = faces.copy()
        flipped[flip_mask] = flipped[flip_mask][:, ::-1]
        mesh.faces = flipped
    return int(flip_mask.sum())


def _fix_inside_out(mesh: trimesh.Trimesh) -> int:
    """Invert each body whose signed volume is negative; return the number inverted."""
    n_bodies, labels = connected_components(_face_graph(mesh), directed=False)
    volume = np.bincount(labels, weights=_signed_volumes(mesh), minlength=n_bodies)
    inverted = volume < 0
    if inverted.any():
        faces = np.asarray(mesh.faces).copy()
        mask = inverted[labels]
        faces[mask] = faces[mask][:, ::-1]
        mesh.faces = faces
    return int(inverted.sum())


def _signed_volumes(mesh: trimesh.Trimesh) -> np.ndarray:
    """(n_faces,) signed volume of the tetrahedron from the origin to each face (mm^3)."""
    tri = np.asarray(mesh.triangles)
    return np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6


def _face_graph(mesh: trimesh.Trimesh) -> coo_matrix:
    adjacency = np.asarray(mesh.face_adjacency)
    n = len(mesh.faces)
    ones = np.ones(len(adjacency), dtype=np.int8)
    return coo_matrix((ones, (adjacency[:, 0], adjacency[:, 1])), shape=(n, n))


def _volume_about_centroid(mesh: trimesh.Trimesh) -> float:
    """Signed volume (mm^3) of the cones from the vertex centroid to every face.

    For a closed surface this is its volume; for an open one it is what a volume routine reads
    off it, the figure reported as the volume before a repair.
    """
    tri = np.asarray(mesh.triangles) - np.asarray(mesh.vertices).mean(axis=0)
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6)


def _manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    return manifold3d.Manifold(
        manifold3d.Mesh64(
            vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float64),
            tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint64),
        )
    )


def _unite_overlapping_bodies(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, int]:
    """The union of ``mesh``'s bodies when some overlap; return it and the bodies united."""
    if mesh.body_count < 2:
        return mesh, 0
    solid = _manifold(mesh)
    if solid.status() != manifold3d.Error.NoError:
        return mesh, 0
    bodies = solid.decompose()
    total = sum(body.volume() for body in bodies)
    union = manifold3d.Manifold.batch_boolean(bodies, manifold3d.OpType.Add)
    if union.volume() >= total * (1 - 1e-9):
        return mesh, 0
    out = union.to_mesh64()
    united = trimesh.Trimesh(
        np.asarray(out.vert_properties, dtype=float)[:, :3],
        np.asarray(out.tri_verts, dtype=np.int64),
        process=False,
    )
    return united, len(bodies) - int(united.body_count)


def _winding_numbers(triangles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of a closed triangle surface at each of ``points``.

    The sum over faces of their solid angle seen from the point, over 4 pi (van Oosterom and
    Strackee's formula): 1 inside a solid, 0 outside, 2 where the surface covers a point twice.
    """
    result = np.empty(len(points))
    step = max(1, 250_000 // max(len(triangles), 1))
    for start in range(0, len(points), step):
        p = points[start : start + step, None, None, :]
        v = triangles[None, :, :, :] - p  # (points, faces, 3 corners, xyz)
        a, b, c = v[:, :, 0], v[:, :, 1], v[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
        div = (
            la * lb * lc
            + np.einsum("pfi,pfi->pf", a, b) * lc
            + np.einsum("pfi,pfi->pf", a, c) * lb
            + np.einsum("pfi,pfi->pf", b, c) * la
        )
        result[start : start + step] = np.arctan2(det, div).sum(axis=1) / (2 * math.pi)
    return result


def _self_intersection(mesh: trimesh.Trimesh) -> int | None:
    """A face whose inside lies inside another part of the surface too, or None.

    Just inside each sampled face (a hair along its inward normal) the winding number of a
    solid is 1; 2 (or 0) there means the surface passes through itself.
    """
    faces = len(mesh.faces)
    rng = np.random.default_rng(0)
    sample = np.sort(rng.choice(faces, size=min(faces, SELF_INTERSECTION_SAMPLES), replace=False))
    areas = np.asarray(mesh.area_faces)[sample]
    sample = sample[areas > 0]
    hair = 1e-5 * float(mesh.scale)
    points = (
        np.asarray(mesh.triangles_center)[sample] - hair * np.asarray(mesh.face_normals)[sample]
    )
    winding = _winding_numbers(np.asarray(mesh.triangles), points)
    bad = np.flatnonzero(np.abs(winding - 1) > 0.5)
    return int(sample[bad[0]]) if bad.size else None


def repair_mesh(
    mesh: trimesh.Trimesh, source: str, max_hole_edges: int = 32
) -> tuple[trimesh.Trimesh, np.ndarray, RepairLog]:
    """Repair ``mesh`` and check it is a solid; ``source`` names it in errors.

    Returns (mesh, origin, log): origin is (n_faces,) int, the input face each output face came
    from (-1 for a hole patch, and for every face when overlapping bodies were united); log
    lists the repairs made (``log.changed`` when one changed the geometry).
    """
    log = RepairLog()
    mesh = mesh.copy()
    n_vertices = len(mesh.vertices)
    mesh.merge_vertices()
    if len(mesh.vertices) < n_vertices:
        log.add(f"merged {n_vertices - len(mesh.vertices)} duplicate vertices", changed=False)
    origin = np.arange(len(mesh.faces))
    keep = mesh.nondegenerate_faces(height=1e-12)
    unique = np.zeros(len(mesh.faces), dtype=bool)
    unique[mesh.unique_faces()] = True
    keep &= unique
    if not keep.all():
        log.add(f"removed {int((~keep).sum())} degenerate or duplicate faces")
        mesh.update_faces(keep)
        origin = origin[keep]
    mesh.remove_unreferenced_vertices()
    if not mesh.is_watertight:
        n_before = len(mesh.faces)
        mesh, holes = _fill_small_holes(mesh, max_hole_edges, source)
        if holes:
            log.add(f"filled {holes} small flat hole(s)")
            origin = np.concatenate([origin, np.full(len(mesh.faces) - n_before, -1)])
    if not mesh.is_watertight:
        open_edges = _open_edge_count(mesh)
        raise MeshError(
            f"{source}: mesh is not watertight ({open_edges} open edges left after filling "
            f"holes of up to {max_hole_edges} edges): close the surface in a mesh editor"
        )
    flipped = _fix_winding(mesh)
    if flipped:
        log.add(f"flipped {flipped} faces to a consistent winding")
    if not mesh.is_winding_consistent:
        raise MeshError(f"{source}: faces cannot be wound consistently (a non-orientable surface)")
    inverted = _fix_inside_out(mesh)
    if inverted:
        log.add(f"turned {inverted} inside-out bod{'y' if inverted == 1 else 'ies'} right way out")
    mesh, united = _unite_overlapping_bodies(mesh)
    if united:
        log.add(f"united {united + 1} overlapping bodies into their union")
        origin = np.full(len(mesh.faces), -1)
    volume = _signed_volumes(mesh).sum()
    if not volume > 1e-12 * max(float(mesh.scale), 1e-12) ** 3:
        raise MeshError(f"{source}: mesh encloses no volume ({volume:.3g} mm^3)")
    crossing = _self_intersection(mesh)
    if crossing is not None:
        raise MeshError(
            f"{source}: the surface passes through itself (inside face {crossing} the solid is "
            "covered twice or not at all): its volume is undefined; fix it in a mesh editor"
        )
    return mesh, origin, log


def repair_warning(source: str, log: RepairLog, before_mm3: float, after_mm3: float) -> str:
    """The one warning line of a repair that changed the geometry."""
    changes = "; ".join(r for r in log if not r.startswith("merged"))
    return (
        f"{source}: repaired the mesh ({changes}): volume {before_mm3:.6g} mm^3 as read, "
        f"{after_mm3:.6g} mm^3 repaired"
    )


def _open_edge_count(mesh: trimesh.Trimesh) -> int:
    key = np.sort(np.asarray(mesh.edges), axis=1)
    _, counts = np.unique(key, axis=0, return_counts=True)
    return int((counts != 2).sum())


def import_mesh(
    path: str | Path,
    face_groups: Mapping[str, Sequence[int]] | None = None,
    max_hole_edges: int = 32,
) -> Part:
    """Load, repair and check a user's mesh as a :class:`Part` of kind ``"mesh"``.

    path : an STL, OBJ, PLY or 3MF file (mm).
    face_groups : optional electrode regions, name -> face indices of the file as loaded. A name
        starting with ``interior`` is an interior region; a trailing ``-N`` is its pair number.
        Faces in no group are unplated. Without groups the whole surface is one region.
    Returns the part; ``info["repairs"]`` lists what was repaired, ``info["bodies"]`` counts
    the solid bodies, ``info["repair_warning"]`` is the warning line of a repair that changed
    the geometry (None if none did), which is also issued as a :class:`RepairWarning`.
    """
    path = Path(path)
    raw = load_mesh_file(path)
    n_raw = len(raw.faces)
    mesh, origin, log = repair_mesh(raw, str(path), max_hole_edges)
    name = path.stem
    if face_groups is None:
        part = Part.whole_surface(mesh, name)
    else:
        if (origin < 0).all():
            raise MeshError(
                f"{path}: its bodies overlap and were united, which renumbers every face: face "
                "groups cannot follow; unite them in the CAD program and export the groups again"
            )
        part = _grouped_part(mesh, name, origin, n_raw, face_groups, str(path))
    warning = None
    if log.changed:
        welded = raw.copy()
        welded.merge_vertices()
        warning = repair_warning(str(path), log, _volume_about_centroid(welded), part.volume_mm3)
        warnings.warn(RepairWarning(warning), stacklevel=2)
    part.info.update(
        {
            "repairs": list(log),
            "bodies": int(mesh.body_count),
            "source": str(path),
            "repair_warning": warning,
        }
    )
    return part


def _grouped_part(
    mesh: trimesh.Trimesh,
    name: str,
    origin: np.ndarray,
    n_raw: int,
    face_groups: Mapping[str, Sequence[int]],
    source: str,
) -> Part:
    raw_region = np.zeros(n_raw + 1, dtype=np.int64)  # last slot: hole patches, unplated
    regions = [ElectrodeRegion(0, UNPLATED, "none", None)]
    for index, (group, faces) in enumerate(face_groups.items(), start=1):
        ids = np.asarray(list(faces), dtype=np.int64)
        if ids.size and (ids.min() < 0 or ids.max() >= n_raw):
            raise MeshError(f"{source}: face group {group!r} names faces outside 0..{n_raw - 1}")
        taken = ids[raw_region[ids] != 0]
        if taken.size:
            other = regions[int(raw_region[taken[0]])].name
            raise MeshError(
                f"{source}: face {int(taken[0])} is in face groups {other!r} and {group!r}: "
                "a face belongs to one electrode region; remove it from one of them"
            )
        raw_region[ids] = index
        match = re.search(r"-(\d+)$", group)
        pair = int(match.group(1)) if match else index - 1
        side = "interior" if group.startswith("interior") else "exterior"
        regions.append(ElectrodeRegion(index, group, side, pair))  # type: ignore[arg-type]
    face_regions = raw_region[np.where(origin < 0, n_raw, origin)]
    return Part(name, "mesh", mesh, face_regions, tuple(regions))
