"""Where the mask goes: the electrode gaps of a part, as a region of every layer.

A part knows its electrode gaps (:func:`~ipmcfab.process.segmentation.segment`: each cut's
centreline and width; :func:`~ipmcfab.process.masking.plan_mask` sizes them into a
:class:`MaskPlan`). In each layer, every cut crossing the layer gives a **strip**, printed by
the mask tool (T1); the rest of the section stays with the precursor (T0).

Two modes (``MaskPlan.mode``):

- ``through-wall`` (default): the strip runs through the whole wall, from the gap on one face
  to the matching gap on the wall's other face (a gap with none across from it gets a skin,
  as below). The strip is mask
  polymer, which never converts and takes no Pt, so it insulates the regions ionically and
  electronically, and its width is the gap width: the hydrolysis front cannot advance into it.
- ``skin``: only a skin of depth ``s`` under each gap, ``s`` = the recipe's Pt penetration plus
  the mask's margin, at least one bead. The precursor under the skin converts from the sides:
  after the bath the front has moved ``D`` (the part's required depth plus the dwell advance,
  :func:`~ipmcfab.process.masking.front_distance_um`) from every wetted face, also sideways
  under the mask. The strip is widened to ``g + 2 D``, so that a band of unconverted precursor
  at least the gap ``g`` wide stays under it through the wall when both faces are masked (an
  ionically insulating strip, and a bond line on unswollen precursor). For ``g`` = 0 this is
  the science review's rule ``t + 2 x advance`` when the wall sets the time (D = t / 2 +
  advance); a part whose deepest point is elsewhere (end blocks) sets a longer bath, so D, and
  the strip, are larger.

The strip of one cut in one layer is built from the section's boundary within half a strip
width of the cut (an arc of the face) and the matching arc on the wall's other face. Through
the wall it is their convex hull when the two gaps are about as wide, else a T square to both
faces (:func:`_through_wall`); in a skin it is the gap's own arc taken ``s`` into the wall with
square ends (a gap across the wall has its own skin). Only the piece touching the cut is kept.

``s`` is max(Pt penetration + margin, one mask bead) (:func:`~ipmcfab.process.masking.plan_mask`):
the recipe's 0.1 mm is what must stay free of Pt, but a band thinner than a bead cannot be
printed to the issue's 2 % bound, and a deeper mask within the skin costs nothing electrically
while an ionomer core remains (0.3 mm of the body's 0.8 mm wall, 0.13 mm of the gripper's).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from ipmcfab.errors import SliceError
from ipmcfab.slicer.regions import LayerRegions

if TYPE_CHECKING:
    from ipmcfab.specs.mask import MaskMaterial

__all__ = [
    "MaskMode",
    "MASK_MODES",
    "DEFAULT_MASK_MODE",
    "resolve_mask_mode",
    "MaskedGap",
    "MaskPlan",
    "layer_strips",
    "strip_in_layer",
]

MaskMode = Literal["through-wall", "skin"]
MASK_MODES: tuple[MaskMode, ...] = ("through-wall", "skin")
#: Default: through-wall. Its strip is the gap itself (1 mm on the preset body) where a skin
#: needs g + 2 D (2.6 mm there), so more of the face stays electrode; it isolates ionically as
#: well as electronically; and the isolation does not rest on the hydrolysis rate, which is not
#: verified (ipmc-notes 1.3). Skin mode keeps the wall's core precursor (it converts to ionomer
#: like the rest) and uses less mask.
DEFAULT_MASK_MODE: MaskMode = "through-wall"


@overload
def resolve_mask_mode(mode: str | None, mask_material: str) -> MaskMode: ...
@overload
def resolve_mask_mode(mode: str | None, mask_material: None) -> None: ...
@overload
def resolve_mask_mode(mode: str | None, mask_material: str | None) -> MaskMode | None: ...
def resolve_mask_mode(mode: str | None, mask_material: str | None) -> MaskMode | None:
    """The mask mode asked for (``DEFAULT_MASK_MODE`` if None), or None without a mask.

    mask_material : the mask's name (None: no mask). Raises SliceError (field ``mask_mode``)
    for a mode that is not one of ``MASK_MODES``, or a mode given without a mask material.
    """
    if mask_material is None:
        if mode is not None:
            raise SliceError(
                "mask_mode is given without a mask material to print: name one (fep-mask)",
                field="mask_mode",
            )
        return None
    if mode is None:
        return DEFAULT_MASK_MODE
    for known in MASK_MODES:
        if mode == known:
            return known
    choices = " or ".join(repr(m) for m in MASK_MODES)
    raise SliceError(f"mask_mode {mode!r}: choose {choices}", field="mask_mode")


#: Step along a cut's centreline when it runs within a layer (mm): a cut that is not vertical
#: gets one strip per step. assumption: a quarter of a bead, well under any strip width.
_ALONG_STEP_MM = 0.1


@dataclass(frozen=True)
class MaskedGap:
    """One printed gap: the regions it separates, the gap and strip widths (mm), its extent.

    centreline_mm : (k, 3) the cut's centreline in the part's frame (mm).
    """

    between: tuple[str, str]
    gap_width_mm: float
    strip_width_mm: float
    length_mm: float
    centreline_mm: NDArray[np.float64]


@dataclass(frozen=True)
class MaskPlan:
    """How the mask is printed on one part.

    mode : "through-wall" or "skin". skin_depth_mm : depth of the skin (skin mode; mm), at
    least one bead. recipe_skin_mm : Pt penetration + margin from the recipes (mm).
    front_mm : hydrolysis front distance from every wetted face after the bath (mm).
    widening_mm : added to each gap's width (mm): 0 through-wall, 2 x front_mm for a skin.
    gaps : the printed gaps. mask : the material. hydrolysis_note : how front_mm was found.
    bead_mm : the mask's bead width (mm); a through-wall strip's flange is two beads deep.
    """

    mode: MaskMode
    skin_depth_mm: float
    recipe_skin_mm: float
    front_mm: float
    widening_mm: float
    gaps: tuple[MaskedGap, ...]
    mask: MaskMaterial
    hydrolysis_note: str
    bead_mm: float

    @property
    def strip_area_mm2(self) -> float:
        """Face area the strips cover beyond the designed gaps (mm^2, one face per cut)."""
        return float(sum((g.strip_width_mm - g.gap_width_mm) * g.length_mm for g in self.gaps))


def _crossings(centreline: NDArray[np.float64], z_lo: float, z_hi: float) -> list[np.ndarray]:
    """(2,) points where ``centreline`` (k, 3) passes through the slab z_lo..z_hi (mm)."""
    z_mid = 0.5 * (z_lo + z_hi)
    points: list[np.ndarray] = []
    for a, b in zip(centreline[:-1], centreline[1:], strict=True):
        lo, hi = min(a[2], b[2]), max(a[2], b[2])
        if hi < z_lo or lo > z_hi:
            continue
        if hi - lo < 1e-9:  # a stretch within the layer: step along it
            n = max(1, int(np.ceil(np.linalg.norm(b[:2] - a[:2]) / _ALONG_STEP_MM)))
            points.extend(a[:2] + (b[:2] - a[:2]) * t for t in np.linspace(0, 1, n + 1))
            continue
        if lo <= z_mid <= hi:
            t = (z_mid - a[2]) / (b[2] - a[2])
            points.append(a[:2] + t * (b[:2] - a[:2]))
    return points


def _arc(boundary: BaseGeometry, point: Point, half_width_mm: float) -> BaseGeometry:
    """The stretch of ``boundary`` within ``half_width_mm`` of ``point`` on the face nearest it.

    Only the connected piece nearest the point counts: a disk wider than the wall also
    reaches the wall's other face, which is not this gap's.
    """
    inside = shapely.intersection(boundary, point.buffer(half_width_mm, quad_segs=32))
    pieces = list(shapely.get_parts(shapely.line_merge(inside))) if not inside.is_empty else []
    return min(pieces, key=point.distance) if pieces else shapely.LineString()


def _inward_normal(section: BaseGeometry, boundary: BaseGeometry, on: Point) -> np.ndarray:
    """(2,) unit normal of the section's boundary at ``on`` pointing into the material."""
    ring = min(shapely.get_parts(boundary), key=lambda r: r.distance(on))
    s, length, step = ring.project(on), ring.length, 0.05
    a = np.array(ring.interpolate((s - step) % length).coords[0])
    b = np.array(ring.interpolate((s + step) % length).coords[0])
    t = b - a
    n = np.array([-t[1], t[0]]) / max(float(np.hypot(*t)), 1e-12)
    probe = Point(np.array(on.coords[0]) + 1e-3 * n)
    return n if section.contains(probe) else -n


def strip_in_layer(
    section: BaseGeometry,
    point_xy: np.ndarray,
    strip_width_mm: float,
    mode: MaskMode,
    skin_depth_mm: float,
    skin_band: BaseGeometry | None = None,
    others: Sequence[tuple[np.ndarray, float]] = (),
    *,
    bead_mm: float,
) -> BaseGeometry:
    """The strip of one gap through ``section`` at ``point_xy`` (a point on the face, mm).

    others : the layer's other gaps, (point, strip width) each: where one of them is on the
    wall's other face, across from this one, the strip ends on that gap's own arc.
    bead_mm : the mask's bead width (mm), which sets a through-wall flange's depth.
    """
    boundary = section.boundary
    on = nearest_points(boundary, Point(point_xy))[0]
    normal = _inward_normal(section, boundary, on)
    x0 = np.array(on.coords[0])
    far = x0 + normal * (4.0 * max(section.bounds[2] - section.bounds[0], 1.0))
    ray = LineString([x0 + 1e-3 * normal, far])
    hits = shapely.intersection(ray, boundary)
    crossing = [np.array(p.coords[0]) for p in shapely.get_parts(hits) if not p.is_empty]
    across = min(crossing, key=lambda c: float(np.hypot(*(c - x0)))) if crossing else x0
    half = 0.5 * strip_width_mm
    far, far_half, partner = Point(across), half, False
    for xy, width in others:
        if float(np.hypot(*(np.asarray(xy) - across))) <= 0.5 * (strip_width_mm + width):
            far, far_half, partner = Point(xy), 0.5 * width, True
            break
    near_arc, far_arc = _arc(boundary, on, half), _arc(boundary, far, far_half)
    # A gap with no gap across from it (the gripper's interior gap over its coupling tab)
    # separates the regions of its own face; a strip through whatever lies behind it would
    # only replace that part with mask: it gets a skin.
    if mode == "skin":
        # Each face's own skin: its arc taken the skin depth in, with square ends. The hull
        # of this arc and the one across would slant the ends wherever the two gaps differ in
        # width (the gripper's 3.72 over 5.82 mm skins); a gap across has its own skin.
        region = shapely.intersection(near_arc.buffer(skin_depth_mm, cap_style="flat"), section)
        anchor = Point(x0 + normal * min(0.5 * skin_depth_mm, 1e-2))
    elif not partner:
        hull = shapely.convex_hull(shapely.union(near_arc, far_arc))
        band = skin_band if skin_band is not None else _skin_band(section, skin_depth_mm)
        region = shapely.intersection(hull, band)
        anchor = Point(x0 + normal * min(0.5 * skin_depth_mm, 1e-2))
    else:
        wall_mm = float(np.hypot(*(across - x0)))
        region = shapely.intersection(_through_wall(near_arc, far_arc, wall_mm, bead_mm), section)
        anchor = Point(0.5 * (x0 + across))
    pieces = [p for p in shapely.get_parts(region) if isinstance(p, Polygon) and p.area > 0]
    touching = [p for p in pieces if p.distance(anchor) < 1e-6]
    return shapely.union_all(touching) if touching else shapely.Polygon()


def _through_wall(
    near_arc: BaseGeometry, far_arc: BaseGeometry, wall_mm: float, bead_mm: float
) -> BaseGeometry:
    """A through-wall strip between a gap's arcs on the two faces of a wall ``wall_mm`` thick.

    Gaps of about one width (within a bead): the hull of the two arcs, a quadrilateral
    through the wall. Otherwise (the gripper's 3.1 mm exterior gap over its 1.0 mm interior
    one), a hull would be a trapezoid whose acute corners (31 deg there) no round bead fills,
    and the corner the mask leaves is the precursor's across the boundary. So the strip is a
    T whose sides meet every face at a right angle: a stem, the narrow gap carried straight
    through the wall, and a flange, the wide gap swept straight into the wall by two beads
    (one loop of whole mask beads; a half-wall flange is filled by one gap-fill bead whose
    round ends stood 4.8 % of the strip out of it, docs/masking.md), but never deeper than
    the wall less one mask bead.
    """
    if abs(near_arc.length - far_arc.length) < bead_mm:
        return shapely.convex_hull(shapely.union(near_arc, far_arc))
    narrow, wide = sorted((near_arc, far_arc), key=lambda a: a.length)
    opposite = [np.asarray(p.coords) for p in shapely.get_parts(narrow)]
    # the narrow arc's footprint on the other face: the wide arc's points nearest its ends
    ends = [shapely.Point(c[0]) for c in opposite] + [shapely.Point(c[-1]) for c in opposite]
    foot = [nearest_points(wide, e)[0] for e in ends]
    stem = shapely.convex_hull(shapely.union_all([narrow, *foot]))
    depth = min(2.0 * bead_mm, wall_mm - bead_mm)
    flange = wide.buffer(depth, cap_style="flat", quad_segs=16)
    return shapely.union(stem, flange)


def _skin_band(section: BaseGeometry, depth_mm: float) -> BaseGeometry:
    return shapely.difference(section, section.buffer(-depth_mm, quad_segs=16))


def layer_strips(
    plan: MaskPlan, regions: Sequence[LayerRegions], offset_mm: NDArray[np.float64]
) -> list[BaseGeometry]:
    """The mask region of every layer (bed coordinates, mm).

    offset_mm : (3,) translation from the part's frame to the bed (the slicer's placement).
    """
    strips: list[BaseGeometry] = []
    for reg in regions:
        section = shapely.union_all(list(reg.islands))
        z_hi = reg.top_z_mm - float(offset_mm[2])
        z_lo = z_hi - reg.height_mm
        band = _skin_band(section, plan.skin_depth_mm) if plan.mode == "skin" else None
        points = [
            (p + offset_mm[:2], gap.strip_width_mm)
            for gap in plan.gaps
            for p in _crossings(gap.centreline_mm, z_lo, z_hi)
        ]
        pieces = [
            strip_in_layer(
                section,
                xy,
                width,
                plan.mode,
                plan.skin_depth_mm,
                band,
                [q for k, q in enumerate(points) if k != i],
                bead_mm=plan.bead_mm,
            )
            for i, (xy, width) in enumerate(points)
        ]
        strips.append(shapely.union_all(pieces) if pieces else shapely.Polygon())
    return strips
