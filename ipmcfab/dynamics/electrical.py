"""The actuators' RC circuits driven by sines, in closed form, and the legs' grip.

Eq. 1 of the paper, ``I/V = (s/R) / (s + 1/RC)``, is the circuit ``R dq/dt + q/C = V(t)`` for
the transferred charge q (I = dq/dt). With the drive ``V = A sin(w t + phi)`` and ``q(0) = 0``
it solves exactly (tau = RC):

    q(t)  = K [(cos phi + w tau sin phi) sin wt + (sin phi - w tau cos phi) cos wt]
            - K (sin phi - w tau cos phi) exp(-t / tau),       K = C A / (1 + (w tau)^2),

the steady sine (amplitude ``C A / sqrt(1 + (w tau)^2)``, lag ``atan(w tau)``) plus the decaying
start-up transient that makes q(0) = 0. So every simulator here evaluates charges and currents
from three coefficients per actuator instead of integrating them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.chain import ChainModel
from ipmcfab.dynamics.drive import DEFAULT_AMPLITUDE_V

__all__ = [
    "ChargeCoefficients",
    "charge_coefficients",
    "grip_fraction",
    "leg_friction",
    "leg_friction_slope",
    "leg_normal_force",
    "GRIP_REFERENCE_V",
    "friction_bound",
    "saturation",
    "leg_friction_force",
]

FloatArray = NDArray[np.float64]

#: The drive amplitude ``ChainModel.grip_force_n`` holds at (the paper's 3 V, the drive's
#: default, which ``ChainModel`` computes it at); a leg driven at A grips with ``A / 3 V`` of it
#: (the blocked force is linear in the charge).
GRIP_REFERENCE_V = DEFAULT_AMPLITUDE_V


@dataclass(frozen=True)
class ChargeCoefficients:
    """``q(t) = sin_c sin(wt) + cos_c cos(wt) + exp_c exp(-t/tau)`` for each gait and actuator.

    Attributes:
        sin_c, cos_c, exp_c: (..., n_a) coefficients in coulomb.
        omega_rad_s: drive angular frequency w.
        tau_s: (n_a,) RC of each actuator.
    """

    sin_c: FloatArray
    cos_c: FloatArray
    exp_c: FloatArray
    omega_rad_s: float
    tau_s: FloatArray

    def charge(self, time_s: FloatArray) -> FloatArray:
        """Charges at ``time_s`` (n_t,): returns (..., n_t, n_a) in C."""
        t = np.asarray(time_s, dtype=float)[:, None]
        wt = self.omega_rad_s * t
        decay = np.exp(-t / self.tau_s)
        return (
            self.sin_c[..., None, :] * np.sin(wt)
            + self.cos_c[..., None, :] * np.cos(wt)
            + self.exp_c[..., None, :] * decay
        )

    def current(self, time_s: FloatArray) -> FloatArray:
        """Currents dq/dt at ``time_s`` (n_t,): returns (..., n_t, n_a) in A."""
        t = np.asarray(time_s, dtype=float)[:, None]
        w = self.omega_rad_s
        decay = np.exp(-t / self.tau_s)
        return (
            w * self.sin_c[..., None, :] * np.cos(w * t)
            - w * self.cos_c[..., None, :] * np.sin(w * t)
            - (self.exp_c / self.tau_s)[..., None, :] * decay
        )


def charge_coefficients(
    phases_rad: FloatArray,
    amplitude_v: FloatArray,
    frequency_hz: float,
    resistance_ohm: FloatArray,
    capacitance_f: FloatArray,
) -> ChargeCoefficients:
    """Closed-form charge of RC actuators driven by ``A sin(2 pi f t + phi)`` from q(0) = 0.

    Args:
        phases_rad: (..., n_a) phase of each actuator's drive (rad).
        amplitude_v: (..., n_a) or broadcastable, drive amplitude A (V).
        frequency_hz: drive frequency f (Hz), shared by all actuators.
        resistance_ohm, capacitance_f: (n_a,) each actuator's R and C.

    Returns:
        The coefficients of the module docstring's formula.
    """
    phi = np.asarray(phases_rad, dtype=float)
    amp = np.broadcast_to(np.asarray(amplitude_v, dtype=float), phi.shape)
    w = 2.0 * np.pi * float(frequency_hz)
    tau = np.asarray(resistance_ohm, dtype=float) * np.asarray(capacitance_f, dtype=float)
    wt = w * tau
    gain = np.asarray(capacitance_f, dtype=float) * amp / (1.0 + wt**2)
    sin_phi, cos_phi = np.sin(phi), np.cos(phi)
    cos_c = gain * (sin_phi - wt * cos_phi)
    return ChargeCoefficients(
        sin_c=gain * (cos_phi + wt * sin_phi),
        cos_c=cos_c,
        exp_c=-cos_c,
        omega_rad_s=w,
        tau_s=tau,
    )


def grip_fraction(
    leg_charge_c: FloatArray, grip_capacitance_f: FloatArray, amplitude_v: FloatArray, width: float
) -> FloatArray:
    """How closed each leg is, ``g = (1 - tanh(q / (width C A))) / 2`` in [0, 1].

    A negative charge closes the gripper (the paper drives the gripper closed with reversed
    polarity); ``width`` (0.1 by default) sets how sharp the switch is relative to the leg's
    full charge C A.
    """
    scale = width * np.asarray(grip_capacitance_f) * np.asarray(amplitude_v)
    return 0.5 * (1.0 - np.tanh(np.asarray(leg_charge_c) / scale))


def _switch(
    model: ChainModel, leg_charge_c: FloatArray, leg_amplitude_v: FloatArray, legs: int | slice
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(c_closed, tanh(q / (width C A)), 1 / (width C A)) of the legs ``legs``."""
    closed = model.node_friction_n_s_per_m[np.array(model.leg_nodes, dtype=int)][legs]
    inv_scale = 1.0 / (model.grip_width_frac * model.grip_capacitance_f[legs])
    inv_scale = inv_scale / np.asarray(leg_amplitude_v)
    return closed, np.tanh(np.asarray(leg_charge_c) * inv_scale), inv_scale


def leg_friction(
    model: ChainModel,
    leg_charge_c: FloatArray,
    leg_amplitude_v: FloatArray,
    legs: int | slice = slice(None),
) -> FloatArray:
    """Friction of legs, ``c = c_closed (c_open_frac + (1 - c_open_frac) g)`` (N s/m).

    The one friction law of every simulator (``chain.py`` states it as an assumption), with
    g the grip fraction of :func:`grip_fraction`, written as ``c_closed (o + (1 - o) / 2) -
    c_closed (1 - o) / 2 tanh(q / (width C A))`` (the same value; this form is the one the fast
    simulator always evaluated, so its speeds did not change by a rounding when it moved here).

    Args:
        model: the chain (its c_closed, grip capacitances, c_open_frac, grip_width_frac).
        leg_charge_c: charges of the legs ``legs``, broadcast against their constants on the
            last axis (one leg: any shape).
        leg_amplitude_v: the legs' drive amplitudes (V), broadcastable to the charges.
        legs: which legs (all by default, or one index).

    Returns:
        The frictions, shaped like the charges.
    """
    closed, switch, _ = _switch(model, leg_charge_c, leg_amplitude_v, legs)
    o = model.c_open_frac
    return closed * (o + (1 - o) * 0.5) - closed * ((1 - o) * 0.5) * switch


def leg_friction_slope(
    model: ChainModel,
    leg_charge_c: FloatArray,
    leg_amplitude_v: FloatArray,
    legs: int | slice = slice(None),
) -> FloatArray:
    """d c / d q of :func:`leg_friction` (N s/m per C), same arguments and shape."""
    closed, switch, inv_scale = _switch(model, leg_charge_c, leg_amplitude_v, legs)
    return -closed * ((1 - model.c_open_frac) * 0.5) * (1.0 - switch**2) * inv_scale


def leg_normal_force(
    model: ChainModel,
    leg_charge_c: FloatArray,
    leg_amplitude_v: FloatArray,
    legs: int | slice = slice(None),
) -> FloatArray:
    """Normal force of legs on the tube, ``N = leg_weight_n + g grip_force_n A / 3 V`` (N).

    Same arguments and shape as :func:`leg_friction`; ``g`` is the grip fraction, so an open
    gripper still rests on the tube with its share of the weight and a closed one adds its grip.
    """
    assert model.leg_weight_n is not None and model.grip_force_n is not None
    amplitude = np.asarray(leg_amplitude_v)
    grip = grip_fraction(
        leg_charge_c, model.grip_capacitance_f[legs], amplitude, model.grip_width_frac
    )
    # grip_force_n holds at the paper's 3 V; the blocked force is linear in the drive.
    grip_force = model.grip_force_n[legs] * (amplitude / GRIP_REFERENCE_V)
    return model.leg_weight_n[legs] + grip * grip_force


def friction_bound(
    model: ChainModel,
    leg_charge_c: FloatArray,
    leg_amplitude_v: FloatArray,
    legs: int | slice = slice(None),
) -> FloatArray:
    """The legs' Coulomb bound ``F = mu N`` (N), :func:`leg_normal_force` times mu (inf with
    ``friction_coefficient = inf``, the viscous limit)."""
    normal = leg_normal_force(model, leg_charge_c, leg_amplitude_v, legs)
    if np.isinf(model.friction_coefficient):
        return np.full_like(normal, np.inf)
    return model.friction_coefficient * normal


def saturation(viscous_force_n: FloatArray, bound_n: FloatArray) -> FloatArray:
    """``tanh(x) / x`` with ``x = viscous_force / bound``: the regularised Coulomb law's secant.

    ``f = -F tanh(c v / F) = -(c s) v`` with ``s = saturation(c v, F)``: 1 while the viscous
    force is far inside the bound (the viscous model, exactly when F = inf), ``F / |c v|`` once
    it would exceed it. Below ``|x| = 1e-4`` the series ``1 - x^2/3`` (error below 1e-17).
    """
    x = np.abs(np.asarray(viscous_force_n, dtype=float)) / np.asarray(bound_n, dtype=float)
    small = x < 1e-4
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 3.0, np.tanh(safe) / safe)


def leg_friction_force(
    model: ChainModel,
    leg_charge_c: FloatArray,
    leg_velocity_m_s: FloatArray,
    leg_amplitude_v: FloatArray,
    legs: int | slice = slice(None),
) -> FloatArray:
    """The legs' friction force on their nodes, ``-F tanh(c v / F)`` (N), the one friction law.

    ``c`` is :func:`leg_friction` (the viscous grip), ``F`` :func:`friction_bound`; shapes as
    in :func:`leg_friction`, the velocities broadcast against the charges.
    """
    c = leg_friction(model, leg_charge_c, leg_amplitude_v, legs)
    viscous = c * np.asarray(leg_velocity_m_s)
    bound = friction_bound(model, leg_charge_c, leg_amplitude_v, legs)
    return -viscous * saturation(viscous, bound)
