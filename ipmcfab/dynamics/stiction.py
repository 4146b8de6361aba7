"""The reduced model of ``fast.py`` with stiction on the legs, for one gait at a time.

The paper blames the gap between its simulated 2.9 cm/min and the robot's 2.15 cm/min on
stiction: "a range of inputs for which the robot will not move, after coming to rest"; its
tracked legs stand still for whole spans (Fig. 8b2) where the viscous model only passes through
zero velocity. This module adds that to the slow-manifold model (leading order in 1/k):

* Leg l has a stiction band ``F_s,l(t) = stiction_force_n (open_frac + (1 - open_frac) g_l(t))``
  (g the grip fraction of ``electrical.py``): a leg at rest stays at rest while the force the
  rest of the robot needs from it stays within the band.
* While leg l is stuck its node does not move, so the mass centre moves with
  ``X' = -d_l'(t)``; the force the tube then exerts on it follows from the rigid-mode momentum
  balance, ``f_l = M_tot X'' + sum_{i != l} c_i (X' + d_i')``. The leg breaks free once
  ``|f_l| > F_s,l``; from then on the viscous rigid-mode ODE of ``fast.py`` takes over with
  continuous velocity.
* A sliding leg sticks when its velocity ``X' + d_l'`` changes sign within a step and the force
  needed to hold it is within its band. At most one leg is stuck at a time (simplification: in
  the quasi-static chain two stuck legs would fix the bodies between them, which their
  charges do not allow); if several qualify, the one with the largest margin sticks.
* At t = 0 the robot is at rest, so a leg that can hold starts stuck.

With ``stiction_force_n = 0`` this reduces to the viscous model (to leading order in 1/k; the
fast simulator also carries the first-order correction), which ``tests/dynamics/test_stiction.py``
checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.chain import ChainModel
from ipmcfab.dynamics.electrical import charge_coefficients, grip_fraction
from ipmcfab.dynamics.fast import internal_displacement_matrix, phi_functions

__all__ = ["StictionRun", "simulate_with_stiction"]

FloatArray = NDArray[np.float64]
_M_S_TO_CM_MIN = 6000.0


@dataclass(frozen=True)
class StictionRun:
    """One run with stiction.

    Attributes:
        time_s: (n_t,) grid.
        position_m: (n_t, n) node positions.
        stuck_leg: (n_t,) index of the stuck leg at each sample, -1 when none.
        charge_passed_c: (n_a,) integral of |current| over the run, per actuator.
        speed_cm_min: mean node displacement at the end over the duration.
    """

    time_s: FloatArray
    position_m: FloatArray
    stuck_leg: NDArray[np.int64]
    charge_passed_c: FloatArray
    speed_cm_min: float


def simulate_with_stiction(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: FloatArray,
    frequency_hz: float,
    duration_s: float,
    stiction_force_n: float,
    stiction_open_frac: float,
    step_s: float = 0.02,
) -> StictionRun:
    """Run one gait (phases (n_a,), amplitudes (n_a,)) from rest with leg stiction."""
    n_b, n = model.n_bodies, model.n_nodes
    n_steps = max(int(np.ceil(duration_s / step_s)), 1)
    t = np.linspace(0.0, duration_s, n_steps + 1)
    dt = duration_s / n_steps
    coeffs = charge_coefficients(
        np.deg2rad(phases_deg), amplitude_v, frequency_hz, model.resistance_ohm, model.capacitance_f
    )
    q = coeffs.charge(t)  # (n_t, n_a)
    current = coeffs.current(t)
    gain = model.alpha_n_per_c / model.stiffness_n_per_m
    shape = internal_displacement_matrix(model)
    d = (q[:, :n_b] * gain) @ shape.T  # (n_t, n)
    d_rate = (current[:, :n_b] * gain) @ shape.T
    d_accel = np.gradient(d_rate, dt, axis=0)
    legs = np.array(model.leg_nodes, dtype=int)
    grip = grip_fraction(
        q[:, n_b:], model.grip_capacitance_f, amplitude_v[n_b:], model.grip_width_frac
    )
    friction = np.broadcast_to(model.node_friction_n_s_per_m, (t.size, n)).copy()
    closed = model.node_friction_n_s_per_m[legs]
    friction[:, legs] = closed * (model.c_open_frac + (1 - model.c_open_frac) * grip)
    band = stiction_force_n * (stiction_open_frac + (1 - stiction_open_frac) * grip)
    mass = float(model.node_mass_kg.sum())
    a = friction.sum(axis=1) / mass
    u = -(friction * d_rate).sum(axis=1) / mass
    decay, phi1, phi2, phi3 = phi_functions(-0.5 * (a[1:] + a[:-1]) * dt)
    du = u[1:] - u[:-1]
    gain_v = (dt * (phi1 * u[:-1] + phi2 * du)).tolist()
    gain_x = (dt**2 * (phi2 * u[:-1] + phi3 * du)).tolist()
    carry_x = (dt * phi1).tolist()
    decay_l = decay.tolist()
    # Force the tube must give leg l to hold it still: f_l = M X'' + sum_{i != l} c_i (X' + d_i')
    # with X' = -d_l', X'' = -d_l''.
    total_drag = (friction * d_rate).sum(axis=1)
    hold = np.empty((t.size, legs.size))
    for i, node in enumerate(legs):
        others = friction.sum(axis=1) - friction[:, node]
        own = friction[:, node] * d_rate[:, node]
        hold[:, i] = -mass * d_accel[:, node] - others * d_rate[:, node] + (total_drag - own)
    margin = (band - np.abs(hold)).tolist()
    leg_rate = d_rate[:, legs].tolist()
    leg_pos = d[:, legs].tolist()
    velocity = 0.0
    centre = np.zeros(t.size)
    stuck_trace = np.full(t.size, -1, dtype=np.int64)
    stuck = _best_leg(margin[0], range(legs.size))
    if stuck >= 0:
        velocity = -leg_rate[0][stuck]
    stuck_trace[0] = stuck
    x = 0.0
    for k in range(n_steps):
        if stuck >= 0:
            new_velocity = -leg_rate[k + 1][stuck]
            x -= leg_pos[k + 1][stuck] - leg_pos[k][stuck]  # the pinned node stays put
            if margin[k + 1][stuck] < 0.0:
                stuck = -1
        else:
            x += carry_x[k] * velocity + gain_x[k]
            new_velocity = decay_l[k] * velocity + gain_v[k]
            crossing = [
                i
                for i in range(legs.size)
                if (velocity + leg_rate[k][i]) * (new_velocity + leg_rate[k + 1][i]) <= 0.0
                and margin[k + 1][i] >= 0.0
            ]
            if crossing:
                stuck = _best_leg(margin[k + 1], crossing)
                new_velocity = -leg_rate[k + 1][stuck]
        velocity = new_velocity
        centre[k + 1] = x
        stuck_trace[k + 1] = stuck
    position = centre[:, None] + d
    magnitude = np.abs(current)
    charge_passed = (magnitude[:-1] + magnitude[1:]).sum(axis=0) * 0.5 * dt
    speed = float(position[-1].mean() / duration_s * _M_S_TO_CM_MIN)
    return StictionRun(t, position, stuck_trace, charge_passed, speed)


def _best_leg(margins: list[float], candidates: range | list[int]) -> int:
    """Index of the candidate leg with the largest non-negative margin, or -1."""
    best, best_margin = -1, -1.0
    for i in candidates:
        if margins[i] >= 0.0 and margins[i] > best_margin:
            best, best_margin = i, margins[i]
    return best
