"""Exact ellipse geometry: points, normals, arc lengths and the uniform inward offset.

The ellipse is ``p(t) = (a cos t, b sin t)`` with ``a >= b``. Its inward offset by ``w`` is
``q(t) = p(t) - w n(t)`` with ``n`` the outward unit normal; it is a smooth convex curve while
``w < b^2 / a`` (the smallest radius of curvature). Arc lengths come from the incomplete
elliptic integral of the second kind, so they are exact to floating point, not to a mesh.

Useful identities (``nu(t)`` is the direction angle of the normal):
- outer arc length from 0 to t: ``a [E(pi/2 | m) - E(pi/2 - t | m)]`` with ``m = 1 - b^2/a^2``;
- inner arc length: outer arc length minus ``w (nu(t) - nu(0))`` (the offset shortens each
  piece of arc by ``w`` times its turning angle), so the inner perimeter is ``P - 2 pi w``;
- ring area between them: ``w P - pi w^2``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ellipe, ellipeinc

__all__ = [
    "perimeter_mm",
    "point",
    "normal",
    "normal_angle",
    "param_of_normal_angle",
    "param_of_polar_angle",
    "arc_length_mm",
    "param_at_arc_length",
    "ring_area_mm2",
    "cap_area_mm2",
    "cap_arc_param",
]


def perimeter_mm(a_mm: float, b_mm: float) -> float:
    """Exact perimeter (mm) of the ellipse with semi-axes ``a_mm >= b_mm``."""
    return float(4 * a_mm * ellipe(1 - (b_mm / a_mm) ** 2))


def point(a_mm: float, b_mm: float, t: np.ndarray, offset_mm: float = 0.0) -> np.ndarray:
    """Points (n, 2) mm at parameters ``t`` (n,), moved inward along the normal by offset_mm."""
    t = np.asarray(t, dtype=float)
    xy = np.stack([a_mm * np.cos(t), b_mm * np.sin(t)], axis=-1)
    if offset_mm:
        xy = xy - offset_mm * normal(a_mm, b_mm, t)
    return xy


def normal(a_mm: float, b_mm: float, t: np.ndarray) -> np.ndarray:
    """Outward unit normals (n, 2) at parameters ``t`` (n,)."""
    t = np.asarray(t, dtype=float)
    n = np.stack([b_mm * np.cos(t), a_mm * np.sin(t)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def normal_angle(a_mm: float, b_mm: float, t: np.ndarray) -> np.ndarray:
    """Direction angle (rad) of the outward normal at ``t``, continuous in ``t`` (n,)."""
    t = np.asarray(t, dtype=float)
    raw = np.arctan2(a_mm * np.sin(t), b_mm * np.cos(t))
    return t + (raw - t + np.pi) % (2 * np.pi) - np.pi


def param_of_normal_angle(a_mm: float, b_mm: float, nu: np.ndarray) -> np.ndarray:
    """Parameter t (rad) where the normal points at angle ``nu`` (n,), continuous in ``nu``."""
    nu = np.asarray(nu, dtype=float)
    raw = np.arctan2(b_mm * np.sin(nu), a_mm * np.cos(nu))
    return nu + (raw - nu + np.pi) % (2 * np.pi) - np.pi


def param_of_polar_angle(a_mm: float, b_mm: float, phi: np.ndarray) -> np.ndarray:
    """Parameter t (rad) of the outer point seen at polar angle ``phi`` (n,) from the centre."""
    phi = np.asarray(phi, dtype=float)
    raw = np.arctan2(a_mm * np.sin(phi), b_mm * np.cos(phi))
    return phi + (raw - phi + np.pi) % (2 * np.pi) - np.pi


def arc_length_mm(a_mm: float, b_mm: float, t: np.ndarray, offset_mm: float = 0.0) -> np.ndarray:
    """Signed arc length (mm) from t=0 to ``t`` (n,) on the curve offset inward by offset_mm."""
    t = np.asarray(t, dtype=float)
    m = 1 - (b_mm / a_mm) ** 2
    outer = a_mm * (ellipeinc(np.pi / 2, m) - ellipeinc(np.pi / 2 - t, m))
    return outer - offset_mm * normal_angle(a_mm, b_mm, t)


def param_at_arc_length(a_mm: float, b_mm: float, s_mm: float, offset_mm: float = 0.0) -> float:
    """Parameter t whose arc length from t=0 on the offset curve is ``s_mm`` (any sign)."""
    per = perimeter_mm(a_mm, b_mm) - 2 * math.pi * offset_mm
    turns = math.floor(s_mm / per)
    rest = s_mm - turns * per
    # Arc length grows strictly with t (the offset stays inside the evolute), so bisect.
    lo, hi = 0.0, 2 * math.pi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if float(arc_length_mm(a_mm, b_mm, np.array(mid), offset_mm)) < rest:
            lo = mid
        else:
            hi = mid
    return 2 * math.pi * turns + 0.5 * (lo + hi)


def ring_area_mm2(a_mm: float, b_mm: float, wall_mm: float) -> float:
    """Area (mm^2) between the ellipse and its inward offset by ``wall_mm``: t P - pi t^2."""
    return wall_mm * perimeter_mm(a_mm, b_mm) - math.pi * wall_mm**2


def cap_arc_param(a_mm: float, b_mm: float, x_start_mm: float, half_width_mm: float) -> float:
    """Parameter half-range of the outer ellipse inside the strip x >= x_start, |y| <= hw."""
    y_reach = b_mm * math.sqrt(max(0.0, 1 - (x_start_mm / a_mm) ** 2))
    y_cover = min(half_width_mm, y_reach)
    return math.asin(min(1.0, y_cover / b_mm))


def cap_area_mm2(a_mm: float, b_mm: float, x_start_mm: float, half_width_mm: float) -> float:
    """Area (mm^2) of the ellipse inside the strip ``x >= x_start``, ``|y| <= half_width``.

    Integrates ``a sqrt(1 - y^2/b^2) - x_start`` over the |y| range where it is positive.
    """
    y_reach = b_mm * math.sqrt(max(0.0, 1 - (x_start_mm / a_mm) ** 2))
    y1 = min(half_width_mm, y_reach)

    def primitive(y: float) -> float:
        return (a_mm / b_mm) * (
            y / 2 * math.sqrt(b_mm**2 - y**2) + b_mm**2 / 2 * math.asin(y / b_mm)
        )

    return 2 * (primitive(y1) - x_start_mm * y1)
