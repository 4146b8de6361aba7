"""Eq. 6 built for any n, against the paper's printed three-node matrices and Eqs. 3-5."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.dynamics.statespace import eq6_matrices


def test_three_node_example_equals_the_paper() -> None:
    # Distinct values so that any transposition or misplaced index shows.
    m1, m2, m3 = 1.4e-3, 1.7e-3, 1.2e-3
    b1, b2 = 0.059, 0.063
    k1, k2 = 130.0, 65.0
    c1, c2, c3 = 0.056, 0.0565, 0.057
    eq6 = eq6_matrices(np.array([m1, m2, m3]), [b1, b2], [k1, k2], np.array([c1, c2, c3]))
    # The paper's printed matrices (Eq. 6 and below), entry by entry.
    paper_a11 = [
        [(-c1 - b1) / m1, b1 / m2, 0],
        [b1 / m1, (-c2 - b1 - b2) / m2, b2 / m3],
        [0, b2 / m2, (-c3 - b2) / m3],
    ]
    paper_a12 = [[-k1, k1, 0], [k1, -k1 - k2, k2], [0, k2, -k2]]
    paper_a21 = np.diag([1 / m1, 1 / m2, 1 / m3])
    paper_b1 = [[-1, 0], [1, -1], [0, 1]]
    np.testing.assert_allclose(eq6.a11, paper_a11, rtol=1e-14)
    np.testing.assert_allclose(eq6.a12, paper_a12, rtol=1e-14)
    np.testing.assert_allclose(eq6.a21, paper_a21, rtol=1e-14)
    np.testing.assert_allclose(eq6.b1, paper_b1)
    # In a velocity formulation the same terms divide rows, not columns: the two differ.
    velocity_form = -np.diag(1 / np.array([m1, m2, m3])) @ (-np.array(paper_a11) * [m1, m2, m3])
    assert not np.allclose(velocity_form, paper_a11)


def _eqs_3_to_5(m, b, k, c, x, v, f):  # type: ignore[no-untyped-def]
    """m x'' from the paper's scalar Eqs. 3-5, written out node by node."""
    n = len(m)
    out = np.zeros(n)
    for i in range(n):
        total = -c[i] * v[i]
        if i > 0:
            total += b[i - 1] * (v[i - 1] - v[i]) + k[i - 1] * (x[i - 1] - x[i]) + f[i - 1]
        if i < n - 1:
            total += b[i] * (v[i + 1] - v[i]) + k[i] * (x[i + 1] - x[i]) - f[i]
        out[i] = total
    return out


@given(n=st.integers(2, 7), seed=st.integers(0, 2**16))
def test_eq6_reproduces_eqs_3_to_5_for_any_n(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.5e-3, 2e-3, n)
    b = rng.uniform(0.01, 0.1, n - 1)
    k = rng.uniform(10, 200, n - 1)
    c = rng.uniform(0.001, 0.1, n)
    x, v, f = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n - 1)
    eq6 = eq6_matrices(m, b, k, c)
    p = m * v
    dp = eq6.a11 @ p + eq6.a12 @ x + eq6.b1 @ f
    np.testing.assert_allclose(dp, _eqs_3_to_5(m, b, k, c, x, v, f), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(eq6.a21 @ p, v, rtol=1e-12)
    # Internal forces cancel: total momentum changes only through friction.
    np.testing.assert_allclose(dp.sum(), -(c * v).sum(), rtol=1e-9, atol=1e-12)
    assert eq6.system_matrix().shape == (2 * n, 2 * n)
    assert eq6.input_matrix().shape == (2 * n, n - 1)
