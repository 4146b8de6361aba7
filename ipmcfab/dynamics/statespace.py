"""The full-order chain model of Eq. 6: momenta and displacements, for any number of nodes.

Derivation. Eqs. 3-5 in matrix form are ``M x'' = -(B + C) x' - K x + B1 F`` with

* ``M = diag(m_1..m_n)`` the node masses,
* ``B`` and ``K`` the chain Laplacians of the dampers b_i and springs k_i (body i joins nodes i
  and i+1: ``B[i, i] += b_i``, ``B[i+1, i+1] += b_i``, ``B[i, i+1] = B[i+1, i] = -b_i``),
* ``C = diag(c_1..c_n)`` the (switching) leg frictions,
* ``B1`` the (n, n-1) incidence matrix: F_i pushes node i back (-1) and node i+1 forward (+1).

With momenta ``p = M x'`` as states, ``x' = M^-1 p`` and

    p' = -(B + C) M^-1 p - K x + B1 F,        x' = M^-1 p,

which is Eq. 6 with ``A11 = -(B + C) M^-1``, ``A12 = -K``, ``A21 = M^-1``. Because M^-1
multiplies from the right, entry (i, j) of A11 is divided by m_j, the mass of the *column*:
row 1 of the three-node example reads ``(-c1 - b1)/m1, b1/m2, 0`` -- exactly the paper's
printed A11. It looks transposed next to a velocity formulation (where ``-M^-1 (B + C)`` divides
row i by m_i), but with momenta it is right. See ``tests/dynamics/test_statespace.py`` for the
comparison entry by entry, and the docs for the small misprints around Eq. 6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Eq6Matrices",
    "chain_laplacian",
    "force_incidence",
    "eq6_matrices",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Eq6Matrices:
    """The blocks of Eq. 6 for one friction state.

    Attributes:
        a11: (n, n) momentum-to-momentum block, ``-(B + C) M^-1`` (1/s).
        a12: (n, n) displacement-to-momentum block, ``-K`` (N/m).
        a21: (n, n) momentum-to-velocity block, ``M^-1`` (1/kg).
        b1: (n, n - 1) force incidence (dimensionless).
    """

    a11: FloatArray
    a12: FloatArray
    a21: FloatArray
    b1: FloatArray

    def system_matrix(self) -> FloatArray:
        """The (2n, 2n) state matrix ``[[A11, A12], [A21, 0]]`` acting on ``[p; x]``."""
        n = self.a11.shape[0]
        return np.block([[self.a11, self.a12], [self.a21, np.zeros((n, n))]])

    def input_matrix(self) -> FloatArray:
        """The (2n, n - 1) input matrix ``[B1; 0]`` acting on F."""
        n = self.a11.shape[0]
        return np.vstack([self.b1, np.zeros((n, n - 1))])


def chain_laplacian(coefficients: FloatArray) -> FloatArray:
    """(n, n) Laplacian of n-1 elements joining consecutive nodes (coefficients (n-1,))."""
    values = np.asarray(coefficients, dtype=float)
    n = values.size + 1
    matrix = np.zeros((n, n))
    idx = np.arange(n - 1)
    matrix[idx, idx] += values
    matrix[idx + 1, idx + 1] += values
    matrix[idx, idx + 1] = -values
    matrix[idx + 1, idx] = -values
    return matrix


def force_incidence(n_nodes: int) -> FloatArray:
    """(n, n-1) matrix B1: force i pushes node i by -1 and node i+1 by +1 (Eqs. 3-5)."""
    b1 = np.zeros((n_nodes, n_nodes - 1))
    idx = np.arange(n_nodes - 1)
    b1[idx, idx] = -1.0
    b1[idx + 1, idx] = 1.0
    return b1


def eq6_matrices(
    mass_kg: FloatArray,
    damping_n_s_per_m: FloatArray,
    stiffness_n_per_m: FloatArray,
    friction_n_s_per_m: FloatArray,
) -> Eq6Matrices:
    """Build Eq. 6 for node masses (n,), dampers (n-1,), springs (n-1,) and frictions (n,)."""
    mass = np.asarray(mass_kg, dtype=float)
    inv_mass = np.diag(1.0 / mass)
    damping = chain_laplacian(damping_n_s_per_m) + np.diag(np.asarray(friction_n_s_per_m))
    return Eq6Matrices(
        a11=-damping @ inv_mass,
        a12=-chain_laplacian(stiffness_n_per_m),
        a21=inv_mass,
        b1=force_incidence(mass.size),
    )
