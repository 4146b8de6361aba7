"""Stiffness of the elliptical ring along its major axis, by curved-beam theory (Castigliano).

The linear actuator is a closed ring of uniform wall ``t`` whose outer boundary is the ellipse
with semi-axes ``a`` (along x, the axis the pockets sit on) and ``b``; its inner boundary is the
inward offset of that ellipse (geometry issue). Its centreline is therefore the parallel curve
at ``t/2`` inside the outer ellipse, not an ellipse.

Why Castigliano on the centreline, and why it is enough
-------------------------------------------------------
The wall is thin against the ring (geometry refuses ``t >= b^2/a``, the smallest radius of
curvature), so the ring is a slender curved beam: plane sections, bending about the axis of
the height, plus the axial and shear energy of the wall as corrections. Pull the ring apart
with ``P`` at the two ends of the a-axis. Cut it on the b-axis: by symmetry about both axes the
cut carries a normal force ``P/2``, no shear, and an unknown moment ``M0`` (one redundant).
On the quarter from the a-axis end to the b-axis end the bending moment is
``M(s) = M0 + (P/2) (y_B - y(s))``; the cut does not rotate, so ``dU/dM0 = 0`` gives
``M0`` such that ``M(s) = (P/2) (ybar - y(s))``, with ``ybar`` the arc-length mean of ``y`` over
the quarter. The strain energy of the whole ring then gives, by Castigliano, the change of the
distance between the load points::

    delta / P = int_quarter (y - ybar)^2 / (E I) ds
              + int_quarter cos^2(phi) / (E A) + kappa_s sin^2(phi) / (G A) ds

(``phi`` the tangent angle, ``kappa_s = 6/5`` for a rectangular section). For a circle of
centreline radius ``R`` this is ``R^3 (pi/4 - 2/pi) / (E I) + (pi R / 4)(1/(E A) + kappa_s/(G A))``,
the thin-ring result of Timoshenko's *Strength of Materials*; the tests check it, and check the
ellipse against an independent finite-element model of straight frame elements.

Integrals use Gauss-Legendre quadrature in the outer ellipse's parameter angle, where the
integrands are smooth: 64 points per quarter are exact to machine precision for the preset
shapes.

The coupling pockets sit in solid end blocks at the ends of the a axis (the ellipse's caps
beyond ``x_start``, within ``|y| <= half_width``). Those blocks are many walls thick, so they are
taken as rigid: stations of the centreline inside a cap store no energy, and the redundant is
found over the flexible stations only (``ybar`` is then the mean of ``|y|`` over the flexible
arc). Not modelled: the Winkler-Bach correction of thick curved beams (of order
``(t/rho)^2``, under 5 % while the wall is under a fifth of the smallest radius of curvature),
and the coupling to the neighbouring parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import roots_legendre

from ipmcfab.errors import SpecError

__all__ = [
    "SHEAR_CORRECTION_RECTANGLE",
    "RingCentreline",
    "RingStiffness",
    "ring_centreline",
    "ring_stiffness",
    "ring_extension_from_eigencurvature",
]

#: Energy shear-correction factor of a rectangular section (Timoshenko).
SHEAR_CORRECTION_RECTANGLE = 6.0 / 5.0


@dataclass(frozen=True)
class RingCentreline:
    """Quadrature stations on the whole centreline, counter-clockwise from the +a end.

    theta : (n,) outer-ellipse parameter angle of each station (rad), in [0, 2 pi).
    x_m, y_m : (n,) centreline coordinates (m).
    ds_m : (n,) quadrature weight = arc length carried by each station (m); sums to the length.
    tangent_angle_rad : (n,) angle of the tangent to the x axis.
    unit_moment_m : (n,) bending moment per unit pulling load at each station (N m per N);
        positive where it sharpens the ring's curvature (near the ends of the a axis).
    flexible : (n,) bool, False for stations inside a rigid end block.
    """

    theta: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    ds_m: np.ndarray
    tangent_angle_rad: np.ndarray
    unit_moment_m: np.ndarray
    flexible: np.ndarray

    @property
    def length_m(self) -> float:
        """Length of the centreline (m)."""
        return float(self.ds_m.sum())


@dataclass(frozen=True)
class RingStiffness:
    """The ring's compliance along its a axis, split by energy term, and its stiffness."""

    bending_compliance_m_per_n: float
    axial_compliance_m_per_n: float
    shear_compliance_m_per_n: float

    @property
    def compliance_m_per_n(self) -> float:
        """Total compliance (m/N): extension of the a axis per unit pulling load."""
        return (
            self.bending_compliance_m_per_n
            + self.axial_compliance_m_per_n
            + self.shear_compliance_m_per_n
        )

    @property
    def stiffness_n_per_m(self) -> float:
        """Stiffness k (N/m) between the two ends of the a axis."""
        return 1.0 / self.compliance_m_per_n


def _check_ring(a_m: float, b_m: float, wall_m: float) -> None:
    if not (a_m > 0 and b_m > 0 and wall_m > 0):
        raise SpecError(
            f"ring: semi-axes and wall must be positive, got a={a_m} m, b={b_m} m, wall={wall_m} m"
        )
    rho_min = min(a_m, b_m) ** 2 / max(a_m, b_m)
    if wall_m >= rho_min:
        raise SpecError(
            f"ring: wall {wall_m * 1e3:.3g} mm is not thinner than the smallest radius of "
            f"curvature {rho_min * 1e3:.3g} mm (b^2/a): make the wall thinner"
        )


@lru_cache(maxsize=8)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    nodes, weights = roots_legendre(n)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def ring_centreline(
    a_m: float,
    b_m: float,
    wall_m: float,
    n_per_quarter: int = 64,
    rigid_cap: tuple[float, float] | None = None,
) -> RingCentreline:
    """Return quadrature stations on the centreline of a uniform-wall elliptical ring.

    a_m, b_m : outer semi-axes (m); the load acts along the a axis (x).
    wall_m : wall thickness (m), measured along the outer ellipse's normal.
    n_per_quarter : Gauss-Legendre points per quarter (per piece of it, with end blocks).
    rigid_cap : (x_start_m, half_width_m) of the rigid end blocks (the part of the ring whose
        outer face lies at ``|x| >= x_start`` and ``|y| <= half_width``), or None.
    """
    _check_ring(a_m, b_m, wall_m)
    if n_per_quarter < 2:
        raise ValueError(f"n_per_quarter must be at least 2, got {n_per_quarter}")
    # The block's edge is a kink of the integrands: put it on a quadrature break, so each
    # piece is smooth and Gauss-Legendre keeps its spectral accuracy.
    edges = [0.0, np.pi / 2.0]
    if rigid_cap is not None:
        x_start, half_width = rigid_cap
        t_cap = min(
            math.acos(min(1.0, max(-1.0, x_start / a_m))), math.asin(min(1.0, half_width / b_m))
        )
        if 0.0 < t_cap < np.pi / 2.0:
            edges = [0.0, t_cap, np.pi / 2.0]
    nodes, weights = _gauss_legendre(int(n_per_quarter))
    pieces = [
        (lo + (nodes + 1.0) * (hi - lo) / 2.0, weights * (hi - lo) / 2.0)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    ]
    quarter = np.concatenate([p[0] for p in pieces])  # in [0, pi/2]
    w_quarter = np.concatenate([p[1] for p in pieces])
    # The ring is symmetric about both axes: mirror the first quarter into the other three.
    theta = np.concatenate([quarter, np.pi - quarter, np.pi + quarter, 2.0 * np.pi - quarter])
    order = np.argsort(theta)
    theta = theta[order]
    w_theta = np.tile(w_quarter, 4)[order]

    sin, cos = np.sin(theta), np.cos(theta)
    speed = np.hypot(a_m * sin, b_m * cos)  # |dP/dtheta| of the outer ellipse
    curvature = a_m * b_m / speed**3
    normal = np.stack([b_m * cos, a_m * sin], axis=-1) / speed[:, None]  # outward
    half = 0.5 * wall_m
    x = a_m * cos - half * normal[:, 0]
    y = b_m * sin - half * normal[:, 1]
    # A parallel curve at distance h inside has ds = (1 - h kappa) ds_outer.
    ds = w_theta * speed * (1.0 - half * curvature)
    tangent = np.arctan2(b_m * cos, -a_m * sin)

    # M(s) = (P/2)(ybar - |y|) on each quarter (see module docstring); by symmetry the mean of
    # |y| over one quarter equals its mean over the whole ring.
    flexible = np.ones(theta.shape, dtype=bool)
    if rigid_cap is not None:
        # A station is inside a block when its point on the outer face is (the geometry's
        # cap: the outer ellipse beyond x_start within the block's width).
        x_start, half_width = rigid_cap
        x_out, y_out = np.abs(a_m * cos), np.abs(b_m * sin)
        flexible = ~((x_out >= x_start) & (y_out <= half_width))
        if not flexible.any():
            raise SpecError("ring: the end blocks cover the whole ring: nothing left to bend")
    abs_y = np.abs(y)
    ybar = float((abs_y * ds)[flexible].sum() / ds[flexible].sum())
    unit_moment = 0.5 * (ybar - abs_y)
    return RingCentreline(
        theta=theta,
        x_m=x,
        y_m=y,
        ds_m=ds,
        tangent_angle_rad=tangent,
        unit_moment_m=unit_moment,
        flexible=flexible,
    )


def ring_stiffness(
    a_m: float,
    b_m: float,
    wall_m: float,
    height_m: float,
    youngs_modulus_pa: float,
    poisson_ratio: float,
    n_per_quarter: int = 64,
    rigid_cap: tuple[float, float] | None = None,
) -> RingStiffness:
    """Return the stiffness of the ring between the two ends of its a axis.

    a_m, b_m, wall_m : as :func:`ring_centreline`; height_m : extrusion height (m), the width
    of the wall's section. youngs_modulus_pa : E (Pa); poisson_ratio : nu, for G = E/(2(1+nu)).
    rigid_cap : as :func:`ring_centreline`.
    """
    if not (height_m > 0 and youngs_modulus_pa > 0):
        raise SpecError(
            f"ring: height and Young's modulus must be positive, got {height_m} m and "
            f"{youngs_modulus_pa} Pa"
        )
    if not -1.0 < poisson_ratio < 0.5 + 1e-12:
        raise SpecError(f"ring: Poisson's ratio must lie in (-1, 0.5], got {poisson_ratio}")
    line = ring_centreline(a_m, b_m, wall_m, n_per_quarter, rigid_cap)
    area = height_m * wall_m
    inertia = height_m * wall_m**3 / 12.0
    shear_modulus = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    # Internal forces per unit load: the cut's P/2 along x resolved on tangent and normal.
    normal_force = 0.5 * np.cos(line.tangent_angle_rad)
    shear_force = 0.5 * np.sin(line.tangent_angle_rad)
    ds = np.where(line.flexible, line.ds_m, 0.0)
    return RingStiffness(
        bending_compliance_m_per_n=float(
            (line.unit_moment_m**2 * ds).sum() / (youngs_modulus_pa * inertia)
        ),
        axial_compliance_m_per_n=float((normal_force**2 * ds).sum() / (youngs_modulus_pa * area)),
        shear_compliance_m_per_n=float(
            SHEAR_CORRECTION_RECTANGLE * (shear_force**2 * ds).sum() / (shear_modulus * area)
        ),
    )


def ring_extension_from_eigencurvature(
    line: RingCentreline, eigencurvature_per_m: np.ndarray
) -> float:
    """Return the free extension (m) of the a axis under an imposed curvature change.

    By the unit-load theorem the extension is ``sum(kappa0 * m1 * ds)``, with ``m1`` the
    moment per unit load (:attr:`RingCentreline.unit_moment_m`). Positive ``kappa0`` sharpens
    the ring's curvature. eigencurvature_per_m : (n,) at the stations of ``line`` (1/m).
    """
    kappa0 = np.asarray(eigencurvature_per_m, dtype=float)
    if kappa0.shape != line.ds_m.shape:
        raise ValueError(f"eigencurvature must be {line.ds_m.shape}, got {kappa0.shape}")
    return float((kappa0 * line.unit_moment_m * line.ds_m)[line.flexible].sum())
