"""The reference simulator: the full-order model integrated by a stiff solver at tight tolerance.

States ``y = [p (n), x (n), q (n_a)]``: node momenta and displacements of Eq. 6 and the charge
of every actuator's RC circuit (Eq. 1), so nothing is reduced or eliminated. The right-hand side
is Eq. 6 with the leg frictions switched by the legs' charges and bounded by their Coulomb
limit (``electrical.leg_friction_force``), and its exact Jacobian is handed
to scipy's Radau (implicit Runge-Kutta, order 5), which the sub-millisecond spring/damper modes
against the 20 s gait period make necessary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from ipmcfab.dynamics.chain import ChainModel
from ipmcfab.dynamics.drive import (
    DEFAULT_AMPLITUDE_V,
    DEFAULT_DURATION_S,
    DEFAULT_FREQUENCY_HZ,
    M_S_TO_CM_MIN,
)
from ipmcfab.dynamics.electrical import (
    GRIP_REFERENCE_V,
    friction_bound,
    leg_friction,
    leg_friction_slope,
    saturation,
)
from ipmcfab.dynamics.statespace import chain_laplacian, force_incidence
from ipmcfab.errors import IpmcfabError

__all__ = ["ReferenceResult", "reference_rhs", "simulate_reference"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ReferenceResult:
    """One reference run.

    Attributes:
        time_s: (n_t,) output times.
        momentum_kg_m_s: (n_t, n) node momenta.
        position_m: (n_t, n) node displacements from the start.
        charge_c: (n_t, n_a) actuator charges.
        speed_cm_min: mean node displacement at the end over the duration.
        n_rhs: right-hand-side evaluations the solver needed.
    """

    time_s: FloatArray
    momentum_kg_m_s: FloatArray
    position_m: FloatArray
    charge_c: FloatArray
    speed_cm_min: float
    n_rhs: int


class _Rhs:
    """Right-hand side and Jacobian of the full-order model for one gait."""

    def __init__(
        self,
        model: ChainModel,
        phases_rad: FloatArray,
        amplitude_v: FloatArray,
        omega_rad_s: float,
    ) -> None:
        self.model = model
        self.phases_rad = phases_rad
        self.amplitude_v = amplitude_v
        self.omega_rad_s = omega_rad_s
        self._damping = chain_laplacian(model.damping_n_s_per_m)
        self._stiffness = chain_laplacian(model.stiffness_n_per_m)
        self._b1_alpha = force_incidence(model.n_nodes) * model.alpha_n_per_c
        self._legs = np.array(model.leg_nodes, dtype=int)
        self._leg_amplitude_v = amplitude_v[model.n_bodies :]

    def frictions(
        self, q_leg: FloatArray, v: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The node friction forces' secant coefficients (n,), their slopes d f / d v (n,) and
        the legs' d f / d q (n_l,), for ``f = F tanh(c v / F)`` on the legs (viscous elsewhere).
        """
        m = self.model
        legs = self._legs
        amp = self._leg_amplitude_v
        c = m.node_friction_n_s_per_m.copy()
        slope_v = m.node_friction_n_s_per_m.copy()
        c_leg = leg_friction(m, q_leg, amp)
        dc_dq = leg_friction_slope(m, q_leg, amp)
        bound = friction_bound(m, q_leg, amp)
        v_leg = v[legs]
        viscous = c_leg * v_leg
        c[legs] = c_leg * saturation(viscous, bound)
        if np.all(np.isinf(bound)):
            slope_v[legs] = c_leg
            return c, slope_v, dc_dq * v_leg
        x = viscous / bound
        sech2 = 1.0 - np.tanh(x) ** 2
        slope_v[legs] = c_leg * sech2
        # dF/dq: mu grip_force dg/dq, with g = (1 - tanh(q / s)) / 2.
        scale = m.grip_width_frac * m.grip_capacitance_f * amp
        assert m.grip_force_n is not None
        dg_dq = -0.5 * (1.0 - np.tanh(q_leg / scale) ** 2) / scale
        d_bound = m.friction_coefficient * m.grip_force_n * (amp / GRIP_REFERENCE_V) * dg_dq
        df_dq = dc_dq * v_leg * sech2 + d_bound * (np.tanh(x) - x * sech2)
        return c, slope_v, df_dq

    def __call__(self, t: float, y: FloatArray) -> FloatArray:
        m = self.model
        n, n_b = m.n_nodes, m.n_bodies
        p, x, q = y[:n], y[n : 2 * n], y[2 * n :]
        v = p / m.node_mass_kg
        drive = self.amplitude_v * np.sin(self.omega_rad_s * t + self.phases_rad)
        c, _, _ = self.frictions(q[n_b:], v)
        dp = -(self._damping @ v) - c * v - self._stiffness @ x + self._b1_alpha @ q[:n_b]
        dq = (drive - q / m.capacitance_f) / m.resistance_ohm
        return np.concatenate([dp, v, dq])

    def jacobian(self, t: float, y: FloatArray) -> FloatArray:
        """Exact Jacobian of :meth:`__call__` with respect to y."""
        m = self.model
        n, n_b, n_a = m.n_nodes, m.n_bodies, m.n_actuators
        p, q = y[:n], y[2 * n :]
        inv_m = 1.0 / m.node_mass_kg
        _, slope_v, df_dq = self.frictions(q[n_b:], p * inv_m)
        jac = np.zeros((2 * n + n_a, 2 * n + n_a))
        jac[:n, :n] = -(self._damping + np.diag(slope_v)) * inv_m[None, :]
        jac[:n, n : 2 * n] = -self._stiffness
        jac[:n, 2 * n : 2 * n + n_b] = self._b1_alpha
        legs = self._legs
        jac[legs, 2 * n + n_b + np.arange(m.n_legs)] = -df_dq
        jac[n : 2 * n, :n] = np.diag(inv_m)
        idx = 2 * n + np.arange(n_a)
        jac[idx, idx] = -1.0 / m.time_constant_s
        return jac


def reference_rhs(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: float | FloatArray,
    frequency_hz: float,
) -> _Rhs:
    """The full-order right-hand side ``f(t, y)`` (with ``.jacobian(t, y)``) for one gait."""
    phases = np.deg2rad(np.asarray(phases_deg, dtype=float))
    amplitude = np.broadcast_to(np.asarray(amplitude_v, dtype=float), phases.shape).copy()
    return _Rhs(model, phases, amplitude, 2.0 * np.pi * float(frequency_hz))


def simulate_reference(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: float | FloatArray = DEFAULT_AMPLITUDE_V,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    duration_s: float = DEFAULT_DURATION_S,
    time_s: FloatArray | None = None,
    rtol: float = 1e-9,
    max_step_s: float | None = None,
) -> ReferenceResult:
    """Integrate the full-order model of one gait from rest with Radau.

    Inputs are trusted: ``simulate.simulate`` validates them and bounds the run's length.

    Args:
        model: the chain.
        phases_deg: (n_a,) drive phase of each actuator (deg), bodies then legs.
        amplitude_v: scalar or (n_a,) drive amplitude (V).
        frequency_hz: drive frequency (Hz).
        duration_s: run length (s).
        time_s: (n_t,) output times within [0, duration_s]; default 601 points.
        rtol: relative tolerance; absolute tolerances scale with each state's size.
        max_step_s: largest step (default one fiftieth of the drive period, so no grip switch
            is stepped over).

    Returns:
        A :class:`ReferenceResult`.
    """
    rhs = reference_rhs(model, phases_deg, amplitude_v, frequency_hz)
    n, n_a = model.n_nodes, model.n_actuators
    period = 1.0 / frequency_hz
    if time_s is None:
        time_s = np.linspace(0.0, duration_s, 601)
    # Scales: charges ~ C A, displacements ~ mm, momenta ~ g mm/s.
    q_scale = model.capacitance_f * np.max(np.abs(rhs.amplitude_v))
    atol = np.concatenate([np.full(n, 1e-9 * 1e-6), np.full(n, 1e-9 * 1e-3), 1e-9 * q_scale])
    solution = solve_ivp(
        rhs,
        (0.0, float(duration_s)),
        np.zeros(2 * n + n_a),
        method="Radau",
        t_eval=np.asarray(time_s, dtype=float),
        rtol=rtol,
        atol=atol * max(rtol / 1e-9, 1.0),
        jac=rhs.jacobian,
        max_step=max_step_s if max_step_s is not None else period / 50.0,
    )
    if not solution.success:
        raise IpmcfabError(f"reference simulation failed: {solution.message}")
    y = solution.y.T
    position = y[:, n : 2 * n]
    speed = float(np.mean(position[-1]) / duration_s * M_S_TO_CM_MIN)
    return ReferenceResult(
        time_s=solution.t,
        momentum_kg_m_s=y[:, :n],
        position_m=position,
        charge_c=y[:, 2 * n :],
        speed_cm_min=speed,
        n_rhs=int(solution.nfev),
    )
