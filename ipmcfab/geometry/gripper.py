"""The paper's gripper (Fig. 2d,e,g,h): a C-shaped ring around a tube with a protrusion.

Layout (print frame, mm): the tube runs along Z through the origin. The arms are an annulus of
inner radius ``tube_diameter_mm/2 + clearance_mm`` and radial wall ``wall_mm``, extruded from
z=0 to ``height_mm``, with a radial cut centred on -Y between the two arm tips, ``opening_gap_mm``
wide at the inner face (a radial cut keeps the wall uniform up to the tips). The protrusion is
a box at the back (+Y), ``pocket_width_mm + interference_mm`` wide (along X) and
``pocket_depth_mm + interference_mm`` tall (along Z, standing on the bed), that starts in the
middle of the wall and reaches ``pocket_height_mm`` beyond the outer face.

Electrode regions (paper Fig. 2h): pair 0 is the right arm (x > 0), pair 1 the left arm; each
has an exterior region on the outer face (up to the protrusion's edges, at every height) and an
interior region on the inner face (up to an unplated arc of ``electrode_gap_mm`` centred on
+Y). Paper: with the exterior as anode the gripper opens; reversed, it closes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ipmcfab.geometry.part import UNPLATED, ElectrodeRegion, Part
from ipmcfab.geometry.sampling import samples_with_breaks
from ipmcfab.geometry.solid import band, box, to_trimesh, union
from ipmcfab.specs.shapes import GripperSpec

__all__ = ["gripper", "gripper_regions", "GRIPPER_POLARITY", "strip_area_mm2"]

#: What driving a gripper pair with the exterior as anode does (paper, Fig. 2h text).
GRIPPER_POLARITY = "exterior anode: opens; exterior cathode: closes"


def gripper_regions() -> tuple[ElectrodeRegion, ...]:
    """Region table: 0 unplated, 1-2 exterior-0/1, 3-4 interior-0/1 (0 right arm, 1 left)."""
    return (
        ElectrodeRegion(0, UNPLATED, "none", None),
        ElectrodeRegion(1, "exterior-0", "exterior", 0, GRIPPER_POLARITY),
        ElectrodeRegion(2, "exterior-1", "exterior", 1, GRIPPER_POLARITY),
        ElectrodeRegion(3, "interior-0", "interior", 0, GRIPPER_POLARITY),
        ElectrodeRegion(4, "interior-1", "interior", 1, GRIPPER_POLARITY),
    )


def strip_area_mm2(radius_mm: float, half_width_mm: float, y0_mm: float = 0.0) -> float:
    """Area (mm^2) of the disc of ``radius_mm`` inside ``|x| <= half_width``, ``y >= y0``.

    Integrates ``sqrt(R^2 - x^2) - y0`` over the |x| range where it is positive (y0 >= 0).
    """
    x_reach = math.sqrt(max(0.0, radius_mm**2 - y0_mm**2))
    x1 = min(half_width_mm, x_reach)

    def primitive(x: float) -> float:
        r = radius_mm
        return x / 2 * math.sqrt(r * r - x * x) + r * r / 2 * math.asin(x / r)

    return 2 * (primitive(x1) - y0_mm * x1)


def _angles(spec: GripperSpec) -> dict[str, float]:
    r_in, r_out = spec.inner_radius_mm, spec.outer_radius_mm
    return {
        "cut": math.asin(spec.opening_gap_mm / (2 * r_in)),
        "tab_outer": math.asin(spec.protrusion_width_mm / (2 * r_out)),
        "gap_inner": spec.electrode_gap_mm / (2 * r_in),
    }


def gripper(spec: GripperSpec) -> Part:
    """Build the gripper of ``spec`` as a tagged, watertight part.

    Returns a :class:`Part` whose ``info`` holds the closed forms (volume, region areas) and
    the layout (radii, arm angles, protrusion) for downstream stages.
    """
    r_in, r_out, h = spec.inner_radius_mm, spec.outer_radius_mm, spec.height_mm
    ang = _angles(spec)
    half = math.pi / 2
    outer_lo, outer_hi = -half + ang["cut"], 3 * half - ang["cut"]
    inner_lo, inner_hi = outer_lo, outer_hi
    # One shared parameter u in [0, 1] maps linearly to the angle on each face.
    breaks = np.array(
        [
            (half - ang["tab_outer"] - outer_lo) / (outer_hi - outer_lo),
            (half + ang["tab_outer"] - outer_lo) / (outer_hi - outer_lo),
            (half - ang["gap_inner"] - inner_lo) / (inner_hi - inner_lo),
            (half + ang["gap_inner"] - inner_lo) / (inner_hi - inner_lo),
        ]
    )
    step = math.radians(spec.resolution_deg) / (outer_hi - outer_lo)
    u = samples_with_breaks(0.0, 1.0, step, breaks, closed=False)
    theta_out = outer_lo + u * (outer_hi - outer_lo)
    theta_in = inner_lo + u * (inner_hi - inner_lo)
    mid_out = 0.5 * (theta_out[1:] + theta_out[:-1])
    mid_in = 0.5 * (theta_in[1:] + theta_in[:-1])
    outer_region = np.select(
        [mid_out < half - ang["tab_outer"], mid_out > half + ang["tab_outer"]], [1, 2], 0
    )
    inner_region = np.select(
        [mid_in < half - ang["gap_inner"], mid_in > half + ang["gap_inner"]], [3, 4], 0
    )
    arms = band(
        r_out * np.stack([np.cos(theta_out), np.sin(theta_out)], axis=1),
        r_in * np.stack([np.cos(theta_in), np.sin(theta_in)], axis=1),
        h,
        outer_region,
        inner_region,
        closed=False,
        first_id=0,
    )
    pw = spec.protrusion_width_mm
    tab = box(
        np.array([-pw / 2, r_in + spec.wall_mm / 2, 0.0]),
        np.array([pw / 2, r_out + spec.pocket_height_mm, spec.protrusion_depth_mm]),
        face_id=4 * len(u) + 2,
    )
    mesh, face_regions = to_trimesh(union(arms, tab))
    return Part(
        name=spec.name,
        kind="gripper",
        mesh=mesh,
        face_regions=face_regions,
        regions=gripper_regions(),
        spec=spec,
        info=gripper_info(spec),
    )


def gripper_info(spec: GripperSpec) -> dict[str, Any]:
    """Closed forms and layout of the gripper (see :func:`gripper`)."""
    r_in, r_out, h = spec.inner_radius_mm, spec.outer_radius_mm, spec.height_mm
    ang = _angles(spec)
    g, pw = spec.opening_gap_mm, spec.protrusion_width_mm
    annulus = math.pi * (r_out**2 - r_in**2)
    cut = ang["cut"] * (r_out**2 - r_in**2)
    y_base = r_in + spec.wall_mm / 2
    tab_box = pw * (r_out + spec.pocket_height_mm - y_base)
    tab_overlap = strip_area_mm2(r_out, pw / 2, y_base)
    arm_area = annulus - cut
    tab_added = tab_box - tab_overlap
    volume = h * arm_area + spec.protrusion_depth_mm * tab_added
    outer_angle = math.pi - ang["cut"] - ang["tab_outer"]
    inner_angle = math.pi - ang["cut"] - ang["gap_inner"]
    return {
        "centre_xy_mm": [0.0, 0.0],
        "tube_diameter_mm": spec.tube_diameter_mm,
        "clearance_mm": spec.clearance_mm,
        "inner_radius_mm": r_in,
        "outer_radius_mm": r_out,
        "wall_mm": spec.wall_mm,
        "height_mm": h,
        "opening_gap_mm": g,
        "electrode_gap_mm": spec.electrode_gap_mm,
        "arm_outer_angle_deg": math.degrees(outer_angle),
        "arm_inner_angle_deg": math.degrees(inner_angle),
        "arm_outer_length_mm": r_out * outer_angle,
        "arm_inner_length_mm": r_in * inner_angle,
        "arm_mid_length_mm": (r_in + r_out) / 2 * (math.pi - ang["cut"]),
        "opening_half_angle_deg": math.degrees(ang["cut"]),
        "arm_area_mm2": arm_area,
        "volume_mm3": volume,
        "exterior_area_mm2": [h * r_out * outer_angle] * 2,
        "interior_area_mm2": [h * r_in * inner_angle] * 2,
        "protrusion_width_mm": pw,
        "protrusion_depth_mm": spec.protrusion_depth_mm,
        "protrusion_length_mm": spec.pocket_height_mm,
        "protrusion_base_y_mm": y_base,
        "protrusion_tip_y_mm": r_out + spec.pocket_height_mm,
        "interference_mm": spec.interference_mm,
        "polarity": GRIPPER_POLARITY,
    }
