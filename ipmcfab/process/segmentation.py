"""Electrode segmentation: where to cut, what each region is, how to wire the pairs.

After plating, the whole wetted surface carries platinum. Two kinds of border separate the
electrode regions of a :class:`~ipmcfab.geometry.Part`:

- a **cut**, where two plated regions meet on one smooth face. Either the part models the
  gap as a strip of unplated faces (the generated actuator and gripper do), and the cut is
  that strip, its width measured from the mesh; or the regions touch (an imported mesh's face
  groups), and the cut is their shared border with the recipe's ``gap_width_mm``;
- a **mask edge**, where a plated region ends at a sharp edge against unplated faces (top,
  bottom, pockets): those unplated faces must be masked before plating or abraded after, or
  they short the interior to the exterior.

Pairs: exterior k and interior k form pair k, wired to channel k. Polarity per motion is the
part's own, pair by pair (``ElectrodeRegion.forward_anode``, set by the generator from the
part's mechanics): the forward motion (extend / open) puts "+" on that electrode, the reverse
motion swaps the two. For a ring actuator the flank pairs extend with the exterior as anode
(the paper's sentence, Results, Fig. 2) and the pairs on the major-axis ends with the exterior
as cathode (:mod:`ipmcfab.geometry.ring_moment`); a gripper opens with the exterior as anode.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ipmcfab.errors import ProcessError
from ipmcfab.geometry.part import Part

__all__ = [
    "paper_polarity_note",
    "RegionArea",
    "Cut",
    "Channel",
    "Segmentation",
    "MOTIONS",
    "segment",
    "chain_edges",
    "with_printed_gaps",
]

#: Motion names (forward, reverse) by part kind (paper, Results, Fig. 2); forward is the
#: dynamics' positive charge.
MOTIONS: dict[str, tuple[str, str]] = {
    "linear_actuator": ("extend", "contract"),
    "gripper": ("open", "close"),
}
_DEFAULT_MOTIONS = ("forward", "reverse")

#: Faces meeting at less than this angle lie on one smooth face (a cut can run there).
_SMOOTH_RAD = np.deg2rad(30.0)


@dataclass(frozen=True)
class RegionArea:
    """One electrode region: index and name in the part, side, pair, area (mm^2)."""

    index: int
    name: str
    side: str
    pair: int | None
    area_mm2: float


@dataclass(frozen=True)
class Cut:
    """A cut between two regions.

    between : the two region names. width_mm : gap width (measured from the mesh when the
    gap is modelled, the recipe's otherwise). modelled : True when the mesh has the gap strip.
    centreline_mm : (k, 3) polyline along the middle of the cut (mm). length_mm : its length.
    printed : True when the gap is printed in a mask material (no cut is made there);
    strip_width_mm : then the printed strip's width (mm), else None.
    """

    between: tuple[str, str]
    width_mm: float
    modelled: bool
    centreline_mm: np.ndarray
    length_mm: float
    printed: bool = False
    strip_width_mm: float | None = None


@dataclass(frozen=True)
class Channel:
    """One drive channel: the pair it drives and the polarity for each motion.

    polarity : {motion: {"exterior": "+" or "-", "interior": ...}} ("+" = anode), forward
    motion first. forward_anode : the electrode on "+" for the forward motion.
    """

    channel: int
    pair: int
    exterior: str
    interior: str
    polarity: dict[str, dict[str, str]]
    forward_anode: str = "exterior"


@dataclass(frozen=True)
class Segmentation:
    """The segmentation plan of one part.

    regions : every plated region with its area. cuts : the cuts. mask_area_mm2 : unplated area
    to mask or abrade. mask_edge_mm : length of sharp edges between plated and unplated faces.
    channels : wiring table. motions : (exterior-anode motion, exterior-cathode motion).
    gap_width_mm : the recipe's gap width (for cuts the mesh does not model).
    """

    part_name: str
    kind: str
    regions: tuple[RegionArea, ...]
    cuts: tuple[Cut, ...]
    mask_area_mm2: float
    mask_edge_mm: float
    channels: tuple[Channel, ...]
    motions: tuple[str, str]
    gap_width_mm: float
    mask_material: str | None = None
    mask_mode: str | None = None

    @property
    def plated_area_mm2(self) -> float:
        """Sum of the region areas (mm^2)."""
        return float(sum(r.area_mm2 for r in self.regions))

    @property
    def printed_cuts(self) -> tuple[Cut, ...]:
        """The cuts printed in a mask material (no blade needed)."""
        return tuple(c for c in self.cuts if c.printed)

    @property
    def open_cuts(self) -> tuple[Cut, ...]:
        """The cuts still to be made after plating."""
        return tuple(c for c in self.cuts if not c.printed)


def with_printed_gaps(
    seg: Segmentation, strips_mm: dict[tuple[str, str], float], mask_material: str, mode: str
) -> Segmentation:
    """``seg`` with the cuts named in ``strips_mm`` (between -> strip width, mm) marked printed."""
    cuts = tuple(
        replace(c, printed=True, strip_width_mm=strips_mm[c.between])
        if c.between in strips_mm
        else c
        for c in seg.cuts
    )
    return replace(seg, cuts=cuts, mask_material=mask_material, mask_mode=mode)


def chain_edges(edges: np.ndarray) -> list[np.ndarray]:
    """Order undirected edges (m, 2) of vertex indices into chains of vertex indices.

    Each chain is a path or a closed loop (then its first vertex is repeated at the end).
    Branch points end a chain. The walk is a Python loop over edges; borders are short.
    """
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    neighbours: dict[int, list[int]] = {}
    for u, v in edges.tolist():
        neighbours.setdefault(u, []).append(v)
        neighbours.setdefault(v, []).append(u)
    used: set[tuple[int, int]] = set()
    chains = []
    ends = [v for v, n in neighbours.items() if len(n) != 2]
    for start in ends + list(neighbours):
        for nxt in neighbours[start]:
            if (min(start, nxt), max(start, nxt)) in used:
                continue
            chain = [start]
            prev, cur = start, nxt
            used.add((min(prev, cur), max(prev, cur)))
            while True:
                chain.append(cur)
                if len(neighbours[cur]) != 2 or cur == start:
                    break
                step = [w for w in neighbours[cur] if (min(cur, w), max(cur, w)) not in used]
                if not step:
                    break
                prev, cur = cur, step[0]
                used.add((min(prev, cur), max(prev, cur)))
            chains.append(np.array(chain, dtype=np.int64))
    return chains


def _length(polyline: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())


def _point_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Nearest points (n, 3) on ``polyline`` (k, 3) to ``points`` (n, 3)."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    t = np.einsum("nkj,kj->nk", points[:, None, :] - a[None], ab) / np.maximum(
        np.einsum("kj,kj->k", ab, ab), 1e-300
    )
    foot = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    best = np.argmin(np.linalg.norm(foot - points[:, None, :], axis=2), axis=1)
    return foot[np.arange(len(points)), best]


def _border_polyline(mesh: trimesh.Trimesh, edges: np.ndarray) -> np.ndarray:
    """The longest chain of ``edges`` (m, 2) as a (k, 3) polyline."""
    chains = chain_edges(edges)
    best = max(chains, key=lambda c: _length(mesh.vertices[c]))
    return np.asarray(mesh.vertices[best], dtype=np.float64)


def _strip_cuts(part: Part, adj: np.ndarray, labels: np.ndarray, smooth: np.ndarray) -> list[Cut]:
    """Cuts the mesh models as unplated strips between two plated regions."""
    mesh = part.mesh
    plated = np.array([r.plated for r in part.regions])
    bare = ~plated[labels]
    both_bare = bare[adj[:, 0]] & bare[adj[:, 1]] & smooth
    n = len(mesh.faces)
    graph = coo_matrix(
        (np.ones(int(both_bare.sum())), (adj[both_bare, 0], adj[both_bare, 1])), shape=(n, n)
    )
    _, component = connected_components(graph, directed=False)
    # Smooth edges between a bare face and a plated one: the strip's borders.
    touch = smooth & (bare[adj[:, 0]] != bare[adj[:, 1]])
    strip_face = np.where(bare[adj[touch, 0]], adj[touch, 0], adj[touch, 1])
    plated_face = np.where(bare[adj[touch, 0]], adj[touch, 1], adj[touch, 0])
    strip = component[strip_face]
    region = labels[plated_face]
    edge_vertices = mesh.face_adjacency_edges[touch]
    cuts = []
    for comp in np.unique(strip):
        mine = strip == comp
        touching = np.unique(region[mine])
        if len(touching) != 2:
            continue
        ra, rb = (int(r) for r in touching)
        line_a = _border_polyline(mesh, edge_vertices[mine & (region == ra)])
        line_b = _border_polyline(mesh, edge_vertices[mine & (region == rb)])
        across = _point_to_polyline(line_a, line_b)
        centre = 0.5 * (line_a + across)
        width = float(np.linalg.norm(line_a - across, axis=1).mean())
        names = (part.regions[ra].name, part.regions[rb].name)
        cuts.append(Cut(names, width, True, centre, _length(centre)))
    return cuts


def _touching_cuts(
    part: Part, adj: np.ndarray, labels: np.ndarray, smooth: np.ndarray, gap_width_mm: float
) -> list[Cut]:
    """Cuts where two plated regions share a border (no gap strip in the mesh)."""
    plated = np.array([r.plated for r in part.regions])
    la, lb = labels[adj[:, 0]], labels[adj[:, 1]]
    direct = (la != lb) & plated[la] & plated[lb] & smooth
    cuts = []
    pairs = np.sort(np.stack([la[direct], lb[direct]], axis=1), axis=1)
    edges = part.mesh.face_adjacency_edges[direct]
    for ra, rb in np.unique(pairs, axis=0).tolist():
        mine = (pairs[:, 0] == ra) & (pairs[:, 1] == rb)
        for chain in chain_edges(edges[mine]):
            line = np.asarray(part.mesh.vertices[chain], dtype=np.float64)
            names = (part.regions[ra].name, part.regions[rb].name)
            cuts.append(Cut(names, gap_width_mm, False, line, _length(line)))
    return cuts


def _polarity(forward_anode: str, motions: tuple[str, str]) -> dict[str, dict[str, str]]:
    """{forward motion: "+" on forward_anode, reverse motion: swapped}."""
    forward = {"exterior": "+", "interior": "-"}
    if forward_anode == "interior":
        forward = {"exterior": "-", "interior": "+"}
    reverse = {side: "-" if sign == "+" else "+" for side, sign in forward.items()}
    return {motions[0]: forward, motions[1]: reverse}


def _channels(part: Part, motions: tuple[str, str]) -> tuple[Channel, ...]:
    by_pair: dict[int, dict[str, str]] = {}
    anode: dict[int, str] = {}
    for r in part.regions:
        if r.pair is not None and r.side in ("exterior", "interior"):
            by_pair.setdefault(r.pair, {})[r.side] = r.name
            if r.side == "exterior":
                anode[r.pair] = r.forward_anode
    complete = [p for p in sorted(by_pair) if len(by_pair[p]) == 2]
    return tuple(
        Channel(
            i,
            p,
            by_pair[p]["exterior"],
            by_pair[p]["interior"],
            _polarity(anode[p], motions),
            anode[p],
        )
        for i, p in enumerate(complete)
    )


def paper_polarity_note(seg: Segmentation) -> str | None:
    """One line when a part's wiring departs from the paper's "exterior anode extends".

    None when every pair moves forward with its exterior as anode.
    """
    reversed_pairs = [ch.pair for ch in seg.channels if ch.forward_anode != "exterior"]
    if not reversed_pairs:
        return None
    forward = seg.motions[0]
    others = [ch.pair for ch in seg.channels if ch.forward_anode == "exterior"]
    return (
        f"wiring of {seg.part_name!r} follows its mechanics pair by pair: pairs "
        f"{', '.join(map(str, others)) or 'none'} {forward} with the exterior as anode, as the "
        f"paper says, but pairs {', '.join(map(str, reversed_pairs))} {forward} with the "
        "exterior as cathode (the ring's bending moment has the other sign there; wired as "
        "the paper's sentence reads, the ring would hardly move)"
    )


def segment(part: Part, gap_width_mm: float) -> Segmentation:
    """Plan the segmentation of ``part``.

    gap_width_mm : width of cuts the mesh does not model (recipe ``[segmentation]``).
    Returns a :class:`Segmentation`. Raises ProcessError when the part has no plated region.
    """
    mesh = part.mesh
    labels = np.asarray(part.face_regions, dtype=np.int64)
    plated = np.array([r.plated for r in part.regions])
    if not plated.any():
        raise ProcessError(
            f"part {part.name!r} has no plated electrode region: segmentation needs regions; "
            "give the mesh's face groups (regions) or use a shape spec",
            field="regions",
        )
    adj = np.asarray(mesh.face_adjacency, dtype=np.int64)
    smooth = np.asarray(mesh.face_adjacency_angles) < _SMOOTH_RAD
    cuts = _strip_cuts(part, adj, labels, smooth) + _touching_cuts(
        part, adj, labels, smooth, gap_width_mm
    )
    la, lb = labels[adj[:, 0]], labels[adj[:, 1]]
    edge = (plated[la] != plated[lb]) & ~smooth
    ev = mesh.vertices[mesh.face_adjacency_edges[edge]]
    regions = tuple(
        RegionArea(r.index, r.name, r.side, r.pair, part.region_area_mm2(r.index))
        for r in part.regions
        if r.plated
    )
    motions = MOTIONS.get(part.kind, _DEFAULT_MOTIONS)
    bare_area = float(mesh.area_faces[~plated[labels]].sum())
    strip_area = sum(c.width_mm * c.length_mm for c in cuts if c.modelled)
    return Segmentation(
        part_name=part.name,
        kind=part.kind,
        regions=regions,
        cuts=tuple(sorted(cuts, key=lambda c: c.between)),
        mask_area_mm2=max(bare_area - strip_area, 0.0),
        mask_edge_mm=float(np.linalg.norm(ev[:, 1] - ev[:, 0], axis=1).sum()),
        channels=_channels(part, motions),
        motions=motions,
        gap_width_mm=gap_width_mm,
    )
