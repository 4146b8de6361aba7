"""Closed-form RC charges and the grip switch (ipmcfab/dynamics/electrical.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from ipmcfab.dynamics.electrical import charge_coefficients, grip_fraction, leg_friction


@given(
    phase=st.floats(0, 2 * np.pi),
    r=st.floats(50, 500),
    c=st.floats(5e-3, 80e-3),
    f=st.floats(0.01, 1.0),
)
def test_closed_form_solves_the_circuit(phase: float, r: float, c: float, f: float) -> None:
    coeffs = charge_coefficients(
        np.array([phase]), np.array([3.0]), f, np.array([r]), np.array([c])
    )
    t = np.linspace(0, 30, 301)
    q = coeffs.charge(t)[:, 0]
    i = coeffs.current(t)[:, 0]
    drive = 3.0 * np.sin(2 * np.pi * f * t + phase)
    assert abs(q[0]) < 1e-15
    np.testing.assert_allclose(r * i + q / c, drive, atol=1e-9)


def test_closed_form_matches_an_integration() -> None:
    r, c, f, phase = 260.0, 24e-3, 0.05, 1.0
    sol = solve_ivp(
        lambda t, q: (3 * np.sin(2 * np.pi * f * t + phase) - q / c) / r,
        (0, 60),
        [0.0],
        t_eval=np.linspace(0, 60, 61),
        rtol=1e-11,
        atol=1e-14,
    )
    coeffs = charge_coefficients(
        np.array([phase]), np.array([3.0]), f, np.array([r]), np.array([c])
    )
    np.testing.assert_allclose(coeffs.charge(sol.t)[:, 0], sol.y[0], atol=1e-9)


def test_negative_charge_closes_the_leg() -> None:
    cap, amp = 0.05, 3.0
    q = np.array([-cap * amp, 0.0, cap * amp])
    g = grip_fraction(q, cap, amp, 0.1)
    assert g[0] > 0.9999 and abs(g[1] - 0.5) < 1e-12 and g[2] < 1e-4
    c = leg_friction(q, 0.056, cap, amp, 0.05, 0.1)
    np.testing.assert_allclose(c, [0.056, 0.056 * 0.525, 0.056 * 0.05], rtol=1e-3)
