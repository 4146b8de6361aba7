"""Expected mask regions of a layer, built from the mesh's own gap faces (not the mask code).

A gap face is an unplated face joined smoothly to a strip that borders two plated regions; the
layer's gap arcs are those faces cut by trimesh at mid-layer, each segment with its face's
outward normal. The arcs of one gap (on the wall's two faces) lie within a wall's thickness of
each other. The expected strip of a gap, by the rule docs/masking.md gives:

- through-wall, arcs of about one width (within a mask bead): the hull of both arcs;
- through-wall, one arc wider: the narrow arc swept along its normal through the wall (the
  stem) and the wide arc swept along its normal by two mask beads, at most the wall less one
  bead (the flange), so every side meets a face square;
- an arc with none across (the gripper's interior gap over its tab), and skin mode: the arc
  widened along the face by ``widen_mm`` each side, to ``depth_mm`` under the face.

Each tool's deposit is its extrusion lines buffered by half their width (round caps).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import shapely
import trimesh

__all__ = ["gap_faces", "deposit", "expected_strips", "skin_strips", "tool_deposit"]

#: Arcs longer than this are a block's top or bottom edge cut at mid-layer, not a gap (mm).
_MAX_ARC_MM = 4.0
#: Arcs of one gap lie within this of each other (mm): more than the 0.8 mm walls' half.
_CLUSTER_MM = 0.6


def deposit(paths: Iterable) -> shapely.Geometry:
    """Union of every extrusion segment buffered by half its width (mm)."""
    beads = [
        shapely.LineString([a, b]).buffer(w / 2)
        for p in paths
        for a, b, w in zip(p.points[:-1], p.points[1:], p.widths, strict=True)
    ]
    return shapely.union_all(beads) if beads else shapely.Polygon()


def tool_deposit(layer, tool: int) -> shapely.Geometry:
    """The deposit of ``tool`` in a masked layer (its part paths, not its tower)."""
    return deposit([p for r in layer.runs if r.tool == tool for p in r.paths.paths])


def gap_faces(part) -> np.ndarray:
    """Faces of the gap strips: unplated faces joined smoothly (< 30 deg) into a strip that
    borders two different plated regions smoothly (the block, top and pocket faces do not)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = part.mesh
    labels = np.asarray(part.face_regions)
    plated = np.array([r.plated for r in part.regions])[labels]
    adj = mesh.face_adjacency
    smooth = mesh.face_adjacency_angles < np.deg2rad(30)
    both = smooth & ~plated[adj[:, 0]] & ~plated[adj[:, 1]]
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(both.sum()), (adj[both, 0], adj[both, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    touch = smooth & (plated[adj[:, 0]] != plated[adj[:, 1]])
    bare = np.where(plated[adj[touch, 0]], adj[touch, 1], adj[touch, 0])
    other = np.where(plated[adj[touch, 0]], adj[touch, 0], adj[touch, 1])
    keep = [c for c in np.unique(comp[bare]) if len(np.unique(labels[other[comp[bare] == c]])) == 2]
    return np.flatnonzero(~plated & np.isin(comp, keep))


_GAP_MESHES: dict[int, tuple[object, trimesh.Trimesh]] = {}


def _gap_mesh(part) -> trimesh.Trimesh:
    """The part's gap faces as a mesh, found once per part."""
    held = _GAP_MESHES.get(id(part))
    if held is None or held[0] is not part:
        held = (part, part.mesh.submesh([gap_faces(part)], append=True))
        _GAP_MESHES[id(part)] = held
    return held[1]


def _gaps(part, z_part: float, offset: np.ndarray) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Per gap, its segments at z_part (bed frame): ((2, 2) ends, (2,) inward unit normal)."""
    gap = _gap_mesh(part)
    lines, faces = trimesh.intersections.mesh_plane(
        gap, [0, 0, 1], [0, 0, z_part], return_faces=True
    )
    if len(lines) == 0:
        return []
    normals = -gap.face_normals[faces][:, :2]
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    segs = [(seg[:, :2] + offset[:2], n) for seg, n in zip(lines, normals, strict=True)]
    merged = shapely.line_merge(shapely.union_all([shapely.LineString(s) for s, _ in segs]))
    arcs = [g for g in shapely.get_parts(merged) if g.length < _MAX_ARC_MM]
    clusters = shapely.get_parts(shapely.union_all([a.buffer(_CLUSTER_MM) for a in arcs]))
    out = []
    for c in clusters:
        mine = [(s, n) for s, n in segs if c.contains(shapely.LineString(s))]
        if mine:
            out.append(mine)
    return out


def _swept(segments: list[tuple[np.ndarray, np.ndarray]], depth_mm: float) -> shapely.Geometry:
    """Each segment swept along its inward normal by ``depth_mm``; facet wedges closed."""
    quads = [
        shapely.Polygon([s[0], s[1], s[1] + n * depth_mm, s[0] + n * depth_mm]) for s, n in segments
    ]
    eps = 5e-3
    return shapely.union_all(quads).buffer(eps, join_style="mitre").buffer(-eps, join_style="mitre")


def _length(segments: list[tuple[np.ndarray, np.ndarray]]) -> float:
    return float(sum(np.linalg.norm(s[1] - s[0]) for s, _ in segments))


def _sides(gap: list[tuple[np.ndarray, np.ndarray]]) -> tuple[list, list]:
    """The gap's segments on the two faces (inward normals opposed)."""
    ref = gap[0][1]
    a = [(s, n) for s, n in gap if float(np.dot(n, ref)) > 0]
    b = [(s, n) for s, n in gap if float(np.dot(n, ref)) <= 0]
    return a, b


def expected_strips(
    part,
    z_part: float,
    offset: np.ndarray,
    section: shapely.Geometry,
    bead_mm: float,
    lone_depth_mm: float,
) -> tuple[shapely.Geometry, shapely.Geometry]:
    """(through-wall strips, skins of gaps with none across) of the layer at z_part, in bed
    coordinates, cut to ``section``. lone_depth_mm : how deep a lone gap's skin must be."""
    walls, skins = [], []
    for gap in _gaps(part, z_part, offset):
        a, b = _sides(gap)
        if not a or not b:
            skins.append(_swept(a or b, lone_depth_mm))
            continue
        wall = shapely.union_all([shapely.LineString(s) for s, _ in a]).distance(
            shapely.union_all([shapely.LineString(s) for s, _ in b])
        )
        if abs(_length(a) - _length(b)) < bead_mm:
            points = [p for s, _ in gap for p in s]
            walls.append(shapely.convex_hull(shapely.MultiPoint(points)))
            continue
        narrow, wide = sorted((a, b), key=_length)
        flange = min(2 * bead_mm, wall - bead_mm)
        walls.append(shapely.union(_swept(narrow, wall * 1.02), _swept(wide, flange)))
    cut = [shapely.intersection(shapely.union_all(g), section) for g in (walls, skins)]
    return cut[0], cut[1]


def skin_strips(
    part,
    z_part: float,
    offset: np.ndarray,
    section: shapely.Geometry,
    widen_mm: float,
    depth_mm: float,
) -> shapely.Geometry:
    """Skin mode: every gap arc widened along its own face by ``widen_mm`` each side and
    taken ``depth_mm`` under that face (square ends), cut to ``section``."""
    boundary = shapely.line_merge(section.boundary)
    pieces = []
    for gap in _gaps(part, z_part, offset):
        for side in _sides(gap):
            if not side:
                continue
            arc = shapely.union_all([shapely.LineString(s) for s, _ in side])
            near = shapely.intersection(boundary, arc.buffer(widen_mm, quad_segs=16))
            face = [
                g for g in shapely.get_parts(shapely.line_merge(near)) if g.distance(arc) < 1e-3
            ]
            pieces += [g.buffer(depth_mm, cap_style="flat") for g in face]
    return shapely.intersection(shapely.union_all(pieces), section) if pieces else shapely.Polygon()
