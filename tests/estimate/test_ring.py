"""Ring stiffness: closed forms of the circular ring, scaling laws, and an independent FE model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.linalg import spsolve

from ipmcfab.errors import SpecError
from ipmcfab.estimate.ring import (
    SHEAR_CORRECTION_RECTANGLE,
    ring_centreline,
    ring_extension_from_eigencurvature,
    ring_stiffness,
)

E, NU = 20e6, 0.4


def frame_fe(
    a: float,
    b: float,
    wall: float,
    height: float,
    n: int,
    rigid_cap: tuple[float, float] | None = None,
    kappa0=None,
) -> float:
    """Extension of the a axis of the ring by a 2-D frame FE of straight Euler-Bernoulli beams.

    Written independently of ipmcfab.estimate.ring: nodes on the centreline (outer ellipse
    moved inward by wall/2 along its normal), n straight elements with axial and bending
    stiffness, the -a node pinned, the +a node held on the axis. Under unit pull when kappa0 is
    None, else under an imposed curvature kappa0(theta) per element and no load.
    """
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    nrm = np.stack([b * np.cos(t), a * np.sin(t)], 1)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    outer = np.stack([a * np.cos(t), b * np.sin(t)], 1)
    xy = outer - 0.5 * wall * nrm
    area, inertia = height * wall, height * wall**3 / 12
    rows, cols, vals = [], [], []
    f = np.zeros(3 * n)
    for e in range(n):
        i, j = e, (e + 1) % n
        d = xy[j] - xy[i]
        length = float(np.hypot(*d))
        c, s = d / length
        ei = E * inertia
        mid_t = t[e] + np.pi / n
        mid_outer = np.array([a * np.cos(mid_t), b * np.sin(mid_t)])
        if (
            rigid_cap is not None
            and abs(mid_outer[0]) >= rigid_cap[0]
            and abs(mid_outer[1]) <= rigid_cap[1]
        ):
            ei *= 1e3
        ea = E * area * (1e3 if ei > E * inertia * 10 else 1.0)
        kl = np.zeros((6, 6))
        kl[np.ix_([0, 3], [0, 3])] = ea / length * np.array([[1, -1], [-1, 1]])
        l2 = length * length
        kl[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = (ei / length**3) * np.array(
            [
                [12, 6 * length, -12, 6 * length],
                [6 * length, 4 * l2, -6 * length, 2 * l2],
                [-12, -6 * length, 12, -6 * length],
                [6 * length, 2 * l2, -6 * length, 4 * l2],
            ]
        )
        r = np.zeros((6, 6))
        rot = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
        r[:3, :3] = r[3:, 3:] = rot
        dofs = np.r_[3 * i : 3 * i + 3, 3 * j : 3 * j + 3]
        rows.append(np.repeat(dofs, 6))
        cols.append(np.tile(dofs, 6))
        vals.append((r.T @ kl @ r).ravel())
        if kappa0 is not None:
            fl = ei * kappa0(mid_t) * np.array([0, 0, -1, 0, 0, 1.0])
            f[dofs] += r.T @ fl
    plus, minus = 0, n // 2
    if kappa0 is None:
        f[3 * plus] += 0.5
        f[3 * minus] -= 0.5
        # pull apart by 1 N in total: +0.5 on each side equals 1 N across the ring
        f *= 2.0
    fixed = [3 * minus, 3 * minus + 1, 3 * plus + 1]
    free = np.setdiff1d(np.arange(3 * n), fixed)
    k = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n,) * 2
    ).tocsc()
    u = np.zeros(3 * n)
    u[free] = spsolve(k[free][:, free], f[free])
    return float(u[3 * plus] - u[3 * minus])


def circle_compliances(radius: float, wall: float, height: float) -> tuple[float, float, float]:
    """Timoshenko's thin ring under diametral load: bending, axial, shear compliance."""
    inertia, area = height * wall**3 / 12, height * wall
    g = E / (2 * (1 + NU))
    return (
        radius**3 * (math.pi / 4 - 2 / math.pi) / (E * inertia),
        math.pi * radius / 4 / (E * area),
        SHEAR_CORRECTION_RECTANGLE * math.pi * radius / 4 / (g * area),
    )


@pytest.mark.parametrize(("radius_mm", "wall_mm"), [(10.0, 0.5), (6.0, 1.0), (25.0, 0.3)])
def test_circle_matches_thin_ring_closed_form(radius_mm: float, wall_mm: float) -> None:
    r, t, h = radius_mm * 1e-3, wall_mm * 1e-3, 5e-3
    # The centreline of the offset circle is the circle of radius a - t/2, exactly.
    k = ring_stiffness(r + t / 2, r + t / 2, t, h, E, NU)
    bend, axial, shear = circle_compliances(r, t, h)
    assert k.bending_compliance_m_per_n == pytest.approx(bend, rel=1e-12)
    assert k.axial_compliance_m_per_n == pytest.approx(axial, rel=1e-12)
    assert k.shear_compliance_m_per_n == pytest.approx(shear, rel=1e-12)
    # The closed form k = E I / (R^3 (pi/4 - 2/pi)) is the thin limit: the axial and
    # shear terms soften it by a fraction of order (t/R)^2.
    thin = E * h * t**3 / 12 / (r**3 * (math.pi / 4 - 2 / math.pi))
    assert k.stiffness_n_per_m < thin
    assert k.stiffness_n_per_m == pytest.approx(thin, rel=2.0 * (t / r) ** 2)


@pytest.mark.parametrize(
    ("a_mm", "b_mm", "cap"), [(20.0, 8.0, None), (12.0, 9.0, None), (20.0, 8.0, (19.6e-3, 3e-3))]
)
def test_ellipse_matches_independent_frame_fe(a_mm: float, b_mm: float, cap) -> None:
    a, b, t, h = a_mm * 1e-3, b_mm * 1e-3, 0.8e-3, 6e-3
    k = ring_stiffness(a, b, t, h, E, NU, rigid_cap=cap, n_per_quarter=128)
    fe = frame_fe(a, b, t, h, 3200, rigid_cap=cap)
    # The frame FE has no shear energy; compare with bending + axial. Without blocks the two
    # agree to ~1e-6; the FE's block edge falls between nodes, an error first order in 1/n.
    ours = k.bending_compliance_m_per_n + k.axial_compliance_m_per_n
    tol = 1e-4 if cap is None else 5e-3
    assert ours == pytest.approx(fe, rel=tol)


def test_rigid_end_blocks_stiffen_the_ring() -> None:
    a, b, t, h = 20e-3, 8e-3, 0.8e-3, 6e-3
    plain = ring_stiffness(a, b, t, h, E, NU).stiffness_n_per_m
    blocks = [
        ring_stiffness(a, b, t, h, E, NU, rigid_cap=(a - 3e-3, w)).stiffness_n_per_m
        for w in (1e-3, 3e-3, 5e-3)
    ]
    assert plain < blocks[0] < blocks[1] < blocks[2]


@given(
    a_mm=st.floats(8, 40),
    ratio=st.floats(0.3, 1.0),
    wall_frac=st.floats(0.05, 0.6),
    scale_e=st.floats(0.1, 10),
    scale_h=st.floats(0.1, 10),
)
def test_stiffness_scales_with_e_and_height(
    a_mm: float, ratio: float, wall_frac: float, scale_e: float, scale_h: float
) -> None:
    a, b = a_mm * 1e-3, a_mm * ratio * 1e-3
    t = wall_frac * b * b / a
    base = ring_stiffness(a, b, t, 5e-3, E, NU).stiffness_n_per_m
    scaled = ring_stiffness(a, b, t, 5e-3 * scale_h, E * scale_e, NU).stiffness_n_per_m
    assert scaled == pytest.approx(base * scale_e * scale_h, rel=1e-10)


@given(r_mm=st.floats(5, 30), t1=st.floats(0.1, 1.0), t2=st.floats(0.1, 1.0))
def test_bending_stiffness_scales_as_wall_cubed_for_a_fixed_centreline(
    r_mm: float, t1: float, t2: float
) -> None:
    r = r_mm * 1e-3
    k1 = ring_stiffness(r + t1 * 5e-4, r + t1 * 5e-4, t1 * 1e-3, 5e-3, E, NU)
    k2 = ring_stiffness(r + t2 * 5e-4, r + t2 * 5e-4, t2 * 1e-3, 5e-3, E, NU)
    ratio = k1.bending_compliance_m_per_n / k2.bending_compliance_m_per_n
    assert ratio == pytest.approx((t2 / t1) ** 3, rel=1e-10)


def test_quadrature_has_converged() -> None:
    a, b, t, h = 20e-3, 8e-3, 0.8e-3, 6e-3
    coarse = ring_stiffness(a, b, t, h, E, NU, n_per_quarter=64).stiffness_n_per_m
    fine = ring_stiffness(a, b, t, h, E, NU, n_per_quarter=256).stiffness_n_per_m
    assert coarse == pytest.approx(fine, rel=1e-9)


def test_eigencurvature_extension_matches_frame_fe() -> None:
    a, b, t, h = 20e-3, 8e-3, 0.8e-3, 6e-3
    line = ring_centreline(a, b, t, 128)

    def kappa(theta):
        return 10.0 * np.cos(2 * theta)  # 1/m; sharpens near the a ends, flattens near b

    ours = ring_extension_from_eigencurvature(line, kappa(line.theta))
    fe = frame_fe(a, b, t, h, 1600, kappa0=kappa)
    assert ours > 0
    assert ours == pytest.approx(fe, rel=5e-3)


def test_uniform_curvature_change_cannot_extend_a_closed_ring() -> None:
    line = ring_centreline(20e-3, 8e-3, 0.8e-3, 64)
    ext = ring_extension_from_eigencurvature(line, np.full(line.theta.shape, 10.0))
    assert abs(ext) < 1e-15


def test_centreline_length_is_the_mid_wall_perimeter() -> None:
    from scipy.special import ellipe

    a, b, t = 20e-3, 8e-3, 0.8e-3
    line = ring_centreline(a, b, t, 64)
    # The offset by t/2 shortens the perimeter by pi t (turning angle 2 pi).
    assert line.length_m == pytest.approx(4 * a * ellipe(1 - (b / a) ** 2) - math.pi * t, rel=1e-12)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        ((20e-3, 8e-3, 3.2e-3, 6e-3, E, NU), "smallest radius of curvature"),
        ((20e-3, 8e-3, 0.0, 6e-3, E, NU), "must be positive"),
        ((-1.0, 8e-3, 0.8e-3, 6e-3, E, NU), "must be positive"),
        ((20e-3, 8e-3, 0.8e-3, 0.0, E, NU), "must be positive"),
        ((20e-3, 8e-3, 0.8e-3, 6e-3, -E, NU), "must be positive"),
        ((20e-3, 8e-3, 0.8e-3, 6e-3, E, 0.7), "Poisson"),
    ],
)
def test_bad_ring_inputs_raise_one_line_errors(args: tuple[float, ...], fragment: str) -> None:
    with pytest.raises(SpecError, match=fragment) as info:
        ring_stiffness(*args)
    assert "\n" not in str(info.value)
