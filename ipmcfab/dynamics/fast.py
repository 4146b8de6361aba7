"""The fast simulator: a slow-manifold reduction of Eq. 6, batched over gaits.

Derivation (singular perturbation of the mechanics). Write the chain as
``M x'' + (B + C(t)) x' + K x = B1 alpha q(t)``. Its internal modes are fast: with Table 1's
numbers ``b/k ~ c/k ~ 0.5 ms`` and ``sqrt(m/k) ~ 3 ms``, against a drive period of 20 s. Split
the displacements into the mass centre X and internal displacements d,
``x = X 1 + d`` with ``sum_j m_j d_j = 0``.

1. *Internal balance.* The springs carry the actuator forces less what the nodes' inertia,
   friction and dampers take: ``K d = B1 F - [M x'' + (B + C) x']``. The bracket is smaller
   than the spring forces by ``w c / k``, ``w b / k`` (~1e-4) and ``w^2 m / k`` (~1e-6) at
   0.05 Hz. Leading order: ``K d0 = B1 F``, body i's extension ``F_i / k_i = alpha_i q_i / k_i``,
   in closed form from the closed-form charges (``electrical.py``). First order: on a chain,
   body i's spring carries the load summed over nodes 0..i, so the extension correction is
   ``e1_i = sum_{j<=i} [m_j X'' + c_j (X' + d0_j') + (B d0')_j] / k_i`` (the m d0'' part is
   second order and dropped).
2. *Rigid mode, kept exactly.* Summing Eq. 6 over all nodes cancels every internal force
   (``1^T B = 1^T K = 1^T B1 = 0``), leaving ``M_tot X'' = -sum_j c_j(t) (X' + d_j')``. This
   mode is *not* fast when the legs are open (``M_tot / sum_j c_j`` reaches ~0.4 s for LBBL),
   so inertia is kept: with ``V = X'``, ``S(t) = sum_j c_j``, ``h(t) = sum_j c_j d_j'``,

       V' = -a(t) V + u(t),      a = S / M_tot,   u = -h / M_tot.

   It is solved twice: with d0 (to get V and X'' for e1), then with d0 + d1.
3. *Initial layer.* The robot starts at rest with d = 0, which is off the corrected manifold
   by d1(0); in the millisecond layer the friction impulse ``sum_j c_j d1_j(0)`` goes missing
   from the rigid mode, so the outer solution starts from ``M_tot V(0) = -sum_j c_j d1_j(0)``
   (this removed a constant offset of the mass centre that dominated the remaining error).
4. *Coulomb bound.* The legs' friction is ``f = -F tanh(c v / F)`` (``electrical.py``): the
   secant ``c s(v)`` is iterated on the leading-order node velocities, and the rest of the
   model uses the settled coefficients (nothing to do while every ``|c v|`` is far inside F).
5. *Exact-in-the-step integration.* On each step a is held at the mean of its end values and
   u is linear; that ODE is solved exactly with the phi functions (``phi_k(z)``, z = -a dt)
   for V and for its integral X: second order, stable however fast the legs grip. Two grids
   (h, 2h) and Richardson extrapolation remove the h^2 term (:func:`simulate_fast`).

The speed is the mean node displacement at the end over the duration, as in the reference:
``X(T) + mean_j d_j(T)`` (X(0) = 0 and the nodes start at 0). Work is vectorised over gaits
(chunks, arrays (n_t, n_gaits), a time loop of two multiply-adds per step). Measured against
the reference: ``tests/dynamics/test_fast.py`` and ``benchmarks/dynamics.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.chain import ChainModel
from ipmcfab.dynamics.drive import M_S_TO_CM_MIN, MAX_SIMULATION_BYTES
from ipmcfab.dynamics.electrical import (
    ChargeCoefficients,
    charge_coefficients,
    friction_bound,
    leg_friction,
    saturation,
)
from ipmcfab.dynamics.statespace import chain_laplacian

__all__ = [
    "FastTrajectories",
    "STEPS_PER_PERIOD",
    "GAIT_CHUNK",
    "phi_functions",
    "internal_displacement_matrix",
    "fast_speeds",
    "fast_trajectories",
    "peak_bytes",
]

FloatArray = NDArray[np.float64]

#: Fine steps per drive period (0.1 s at 0.05 Hz), from a convergence study against the
#: reference on 30 random gaits per chain: with Richardson extrapolation over 0.1 s and 0.2 s
#: the worst relative speed error is 3e-5 (LBBL) and 1.1e-4 (LBLBL); a single run at 0.05 s
#: gives 2.6e-4 and 2.1e-4 for a third more work.
STEPS_PER_PERIOD = 200
#: Most secant iterations of the legs' Coulomb bound per chunk (each is one rigid-mode solve;
#: a strongly saturated grip converges in ~10-30, one far inside its bound needs none).
_MAX_SECANT_ITERATIONS = 60
#: Below this |c v| / F everywhere the bound is not iterated (see ``_chunk``).
_SECANT_SKIP = 3e-3
#: Gaits simulated at once: small enough for the chunk's arrays to stay in cache.
GAIT_CHUNK = 512


@dataclass(frozen=True)
class FastTrajectories:
    """Fast-simulator trajectories of a batch of gaits (on the coarse grid when extrapolating).

    Attributes:
        speed_cm_min: (n_gaits,) mean node displacement at the end over the duration.
        time_s: (n_t,) grid.
        position_m: (n_gaits, n_t, n) node positions.
        charge_c: (n_gaits, n_t, n_a) charges.
    """

    speed_cm_min: FloatArray
    time_s: FloatArray
    position_m: FloatArray
    charge_c: FloatArray


def phi_functions(z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``exp(z)`` and ``phi1 = (e^z - 1)/z``, ``phi2 = (phi1 - 1)/z``, ``phi3 = (phi2 - 1/2)/z``.

    The recurrences lose about ``eps / z^2`` and are used for |z| >= 0.05; below, the Taylor
    series ``phi_k = sum_j z^j / (j + k)!`` to z^5 (truncation below 1e-11).
    """
    z = np.asarray(z, dtype=float)
    small = np.abs(z) < 0.05
    zs = np.where(small, 1.0, z)
    em1 = np.expm1(zs)
    phi1 = em1 / zs
    phi2 = (phi1 - 1.0) / zs
    phi3 = (phi2 - 0.5) / zs
    if np.any(small):
        zz = z[small]
        phi1[small] = 1 + zz * (1 / 2 + zz * (1 / 6 + zz * (1 / 24 + zz * (1 / 120 + zz / 720))))
        phi2[small] = 1 / 2 + zz * (
            1 / 6 + zz * (1 / 24 + zz * (1 / 120 + zz * (1 / 720 + zz / 5040)))
        )
        phi3[small] = 1 / 6 + zz * (
            1 / 24 + zz * (1 / 120 + zz * (1 / 720 + zz * (1 / 5040 + zz / 40320)))
        )
    return np.exp(z), phi1, phi2, phi3


def internal_displacement_matrix(model: ChainModel) -> FloatArray:
    """(n, n_b) matrix W with ``d = W (alpha q / k)``: internal displacements from extensions.

    Node j sits at the sum of the extensions of bodies 0..j-1 (rear node fixed), minus the
    mass-weighted mean so that ``sum_j m_j d_j = 0`` (d measured from the mass centre).
    """
    n, n_b = model.n_nodes, model.n_bodies
    cumulative = np.tril(np.ones((n, n_b)), k=-1)  # node j gets bodies i < j
    mass = model.node_mass_kg
    return cumulative - (mass @ cumulative) / mass.sum()


def _rigid_mode(
    phis: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    u: FloatArray,
    step_s: float,
    centre: Literal["none", "end", "all"] = "all",
    initial_velocity: FloatArray | float = 0.0,
) -> tuple[FloatArray, FloatArray]:
    """Integrate ``V' = -a V + u`` from ``V = initial_velocity``, X = 0 on the grid.

    Args:
        phis: :func:`phi_functions` of ``-a dt`` on each step, each (n_t - 1, g).
        u: (n_t, g) forcing on the grid.
        centre: return X on the whole grid, only X(T) (shape (1, g)), or nothing (empty).

    Returns:
        V (n_t, g) and X.
    """
    decay, phi1, phi2, phi3 = phis
    du = u[1:] - u[:-1]
    # V_{k+1} = E_k V_k + G_k ;  X_{k+1} = X_k + P_k V_k + H_k  (exact for the step's ODE).
    # Only V recurs; X is a sum once V is known.
    gain_v = step_s * (phi1 * u[:-1] + phi2 * du)
    velocity = np.empty_like(u)
    velocity[0] = initial_velocity
    for k in range(u.shape[0] - 1):
        np.multiply(decay[k], velocity[k], out=velocity[k + 1])
        velocity[k + 1] += gain_v[k]
    if centre == "none":
        return velocity, np.empty((0, u.shape[1]))
    increments = step_s * phi1 * velocity[:-1] + step_s**2 * (phi2 * u[:-1] + phi3 * du)
    if centre == "end":
        return velocity, increments.sum(axis=0, keepdims=True)
    position = np.empty_like(u)
    position[0] = 0.0
    np.cumsum(increments, axis=0, out=position[1:])
    return velocity, position


_Phis = tuple[FloatArray, FloatArray, FloatArray, FloatArray]


@dataclass(frozen=True)
class _Chunk:
    """Speeds (g,) of one chunk; positions (g, n_t, n) and charges (g, n_t, n_a) if kept."""

    speed: FloatArray
    position: FloatArray
    charge: FloatArray


def _chunk(
    model: ChainModel,
    coeffs: ChargeCoefficients,
    amplitude_v: FloatArray,
    time_s: FloatArray,
    step_s: float,
    keep: bool,
) -> _Chunk:
    """Run one chunk of gaits; arrays are time-major (n_t, g), one per actuator or node."""
    n_b, n = model.n_bodies, model.n_nodes
    w = coeffs.omega_rad_s
    t = time_s[:, None]
    sin_wt, cos_wt = np.sin(w * t), np.cos(w * t)
    decay = np.exp(-t / coeffs.tau_s)  # (n_t, n_a)

    # ChargeCoefficients.charge / .current in time-major layout, one actuator at a time: the
    # (g, n_t, n_a) arrays they return would triple the chunk's memory.
    def charge(k: int) -> FloatArray:
        return (sin_wt * coeffs.sin_c[:, k] + cos_wt * coeffs.cos_c[:, k]) + decay[
            :, k : k + 1
        ] * coeffs.exp_c[:, k]

    def current(k: int) -> FloatArray:
        return w * (cos_wt * coeffs.sin_c[:, k] - sin_wt * coeffs.cos_c[:, k]) - decay[
            :, k : k + 1
        ] * (coeffs.exp_c[:, k] / coeffs.tau_s[k])

    # Leading order: extension rates of the bodies, e_i' = alpha_i q_i' / k_i.
    gain = model.alpha_n_per_c / model.stiffness_n_per_m
    ext_rate = [gain[i] * current(i) for i in range(n_b)]
    shape = internal_displacement_matrix(model)  # d = shape @ e
    friction: list[FloatArray | float] = [float(c) for c in model.node_friction_n_s_per_m]
    viscous: dict[int, FloatArray] = {}
    bounds: dict[int, FloatArray] = {}
    for leg, node in enumerate(model.leg_nodes):
        q_leg, amp = charge(n_b + leg), amplitude_v[:, n_b + leg]
        viscous[node] = leg_friction(model, q_leg, amp, leg)
        bounds[node] = friction_bound(model, q_leg, amp, leg)
        friction[node] = viscous[node]
    total_mass = float(model.node_mass_kg.sum())

    def rigid(
        friction: list[FloatArray | float],
    ) -> tuple[FloatArray, list[FloatArray], FloatArray, _Phis, FloatArray]:
        a = sum(friction) / total_mass * np.ones_like(ext_rate[0])
        # h = sum_j c_j d_j' = sum_i cw_i e_i' with cw_i = sum_j c_j shape[j, i].
        cw = [
            np.broadcast_to(sum(friction[j] * shape[j, i] for j in range(n)), a.shape)
            for i in range(n_b)
        ]
        u0 = -sum(cw[i] * ext_rate[i] for i in range(n_b)) / total_mass
        phis = phi_functions(-0.5 * (a[1:] + a[:-1]) * step_s)
        velocity, _ = _rigid_mode(phis, u0, step_s, "none")
        return a, cw, u0, phis, velocity

    a, cw, u0, phis, velocity = rigid(friction)

    # The legs' Coulomb bound (electrical.leg_friction_force): f = -F tanh(c v / F) is the
    # secant c s(v) v; iterate the secant on the leading-order node velocities until it
    # settles. Skipped where every viscous force is far inside its bound (|c v| < 3e-3 F,
    # where s differs from 1 by < 3e-6, far below this simulator's ~1e-4 error): the
    # default robots' forces peak near 1e-3 of theirs.
    def node_force(j: int) -> FloatArray:
        return viscous[j] * (velocity + sum(shape[j, i] * ext_rate[i] for i in range(n_b)))

    for _ in range(_MAX_SECANT_ITERATIONS):
        forces = {j: node_force(j) for j in viscous}
        if all(np.all(np.abs(forces[j]) < _SECANT_SKIP * bounds[j]) for j in viscous):
            break
        for j in viscous:
            friction[j] = viscous[j] * saturation(forces[j], bounds[j])
        previous = velocity
        a, cw, u0, phis, velocity = rigid(friction)
        if np.max(np.abs(velocity - previous)) <= 1e-9 * max(np.max(np.abs(velocity)), 1e-12):
            break
    # First-order correction (next order in 1/k): the springs also carry the nodes' inertia,
    # friction and damping, K d1 = -(m X'' + c X' + (B + C) d0'); on a chain, body i's spring
    # carries the load summed over nodes 0..i, so e1_i = sum_{j <= i} load_j / k_i.
    accel = -a * velocity + u0
    damper = chain_laplacian(model.damping_n_s_per_m) @ shape  # (B d0')_j = damper[j] @ e0'
    ext1_rate = []
    ext1_all = []
    cumulative: FloatArray = np.zeros_like(a)
    for j in range(n_b):
        load_j = (
            model.node_mass_kg[j] * accel
            + friction[j] * (velocity + sum(shape[j, i] * ext_rate[i] for i in range(n_b)))
            + sum(damper[j, i] * ext_rate[i] for i in range(n_b))
        )
        cumulative = cumulative + load_j
        ext1 = cumulative / model.stiffness_n_per_m[j]
        ext1_rate.append(np.gradient(ext1, step_s, axis=0))
        ext1_all.append(ext1)
    h1 = sum(cw[i] * ext1_rate[i] for i in range(n_b))
    # Initial layer: the chain starts at rest with d = 0, off the corrected manifold by d1(0).
    # Over the ms-long layer the friction impulse sum_j c_j d1_j(0) is lost from the rigid mode,
    # so the outer solution starts with M_tot V(0) = -sum_j c_j d1_j(0).
    v_start = -sum(cw[i][0] * ext1_all[i][0] for i in range(n_b)) / total_mass
    velocity, centre = _rigid_mode(
        phis, u0 - h1 / total_mass, step_s, "all" if keep else "end", v_start
    )
    ext1_end = np.array([e[-1] for e in ext1_all])
    ext_end = np.array([gain[i] * charge(i)[-1] for i in range(n_b)]) + ext1_end  # (n_b, g)
    mean_internal_end = shape.mean(axis=0) @ ext_end
    speed = (centre[-1] + mean_internal_end) / time_s[-1] * M_S_TO_CM_MIN
    if not keep:
        return _Chunk(speed, np.empty((0,)), np.empty((0,)))
    charges = np.stack([charge(k) for k in range(model.n_actuators)], axis=-1)  # (n_t, g, n_a)
    extension = charges[..., :n_b] * gain + np.stack(ext1_all, axis=-1)
    position = centre[..., None] + extension @ shape.T  # (n_t, g, n)
    return _Chunk(speed, position.transpose(1, 0, 2), charges.transpose(1, 0, 2))


def _doubles_per_step(model: ChainModel, trajectories: bool) -> int:
    """float64 values one gait holds per fine time step at the peak of :func:`_chunk`.

    Measured with tracemalloc on chains of 1, 2, 6 and 16 bodies (25, 29, 45, 85 values per
    step without trajectories, about twice that with them), rounded up; the legs' Coulomb
    bounds add about 3.5 per leg (LBL 32, LBBL 36, LBBBBBBL 52, LBLBLBL 48)
    (``tests/dynamics/test_fast.py`` checks the estimate against a measurement).
    """
    n_b, n_l = model.n_bodies, model.n_legs
    if trajectories:  # the peak is then the stacked trajectories, where the bounds add less
        return 48 + 9 * n_b + 2 * n_l
    return 24 + 4 * n_b + 4 * n_l


def _n_steps(
    frequency_hz: float, duration_s: float, step_s: float | None, extrapolate: bool
) -> tuple[int, ...]:
    """Steps of each grid: (2 n, n) with Richardson extrapolation, else (n,)."""
    step = step_s if step_s is not None else 1.0 / (float(frequency_hz) * STEPS_PER_PERIOD)
    if not extrapolate:
        return (max(int(np.ceil(duration_s / step)), 1),)
    n_coarse = max(int(np.ceil(duration_s / (2 * step))), 1)
    return (2 * n_coarse, n_coarse)


def peak_bytes(
    model: ChainModel,
    n_gaits: int,
    frequency_hz: float,
    duration_s: float,
    step_s: float | None = None,
    trajectories: bool = False,
    extrapolate: bool = True,
) -> tuple[float, int]:
    """Estimated peak memory of a run (bytes) and the gaits it simulates at once.

    Gaits run in chunks of at most :data:`GAIT_CHUNK`, fewer when a chunk of that size would
    exceed :data:`~ipmcfab.dynamics.drive.MAX_SIMULATION_BYTES`; with ``trajectories`` every
    gait's positions and charges are kept as well.
    """
    n_fine = _n_steps(frequency_hz, duration_s, step_s, extrapolate)[0] + 1
    per_gait = 8.0 * n_fine * _doubles_per_step(model, trajectories)
    chunk = int(min(GAIT_CHUNK, max(n_gaits, 1), max(MAX_SIMULATION_BYTES // per_gait, 1)))
    kept = 0.0
    if trajectories:
        kept = 8.0 * n_gaits * n_fine * (model.n_nodes + model.n_actuators) * 2
    return per_gait * chunk + kept, chunk


def _run_grid(
    model: ChainModel,
    coeffs: ChargeCoefficients,
    amplitude: FloatArray,
    duration_s: float,
    n_steps: int,
    trajectories: bool,
    chunk_gaits: int,
) -> FastTrajectories:
    """Every chunk of gaits on one uniform grid of ``n_steps`` steps (empty arrays but the
    speeds unless ``trajectories``)."""
    time_s = np.linspace(0.0, float(duration_s), n_steps + 1)
    dt = float(duration_s) / n_steps
    speeds, positions, charges = [], [], []
    for start in range(0, amplitude.shape[0], chunk_gaits):
        part = slice(start, start + chunk_gaits)
        chunk_coeffs = ChargeCoefficients(
            sin_c=coeffs.sin_c[part],
            cos_c=coeffs.cos_c[part],
            exp_c=coeffs.exp_c[part],
            omega_rad_s=coeffs.omega_rad_s,
            tau_s=coeffs.tau_s,
        )
        result = _chunk(model, chunk_coeffs, amplitude[part], time_s, dt, trajectories)
        speeds.append(result.speed)
        positions.append(result.position)
        charges.append(result.charge)
    if not trajectories:
        return FastTrajectories(np.concatenate(speeds), time_s, np.empty(0), np.empty(0))
    return FastTrajectories(
        np.concatenate(speeds), time_s, np.concatenate(positions), np.concatenate(charges)
    )


def _run(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: FloatArray,
    frequency_hz: float,
    duration_s: float,
    step_s: float | None,
    extrapolate: bool,
    trajectories: bool,
) -> FastTrajectories:
    phases = np.atleast_2d(np.asarray(phases_deg, dtype=float))
    amplitude = np.broadcast_to(np.asarray(amplitude_v, dtype=float), phases.shape)
    coeffs = charge_coefficients(
        np.deg2rad(phases), amplitude, frequency_hz, model.resistance_ohm, model.capacitance_f
    )
    _, chunk = peak_bytes(
        model, phases.shape[0], frequency_hz, duration_s, step_s, trajectories, extrapolate
    )
    grids = [
        _run_grid(model, coeffs, amplitude, duration_s, n, trajectories, chunk)
        for n in _n_steps(frequency_hz, duration_s, step_s, extrapolate)
    ]
    if len(grids) == 1:
        return grids[0]
    fine, coarse = grids
    speed = (4 * fine.speed_cm_min - coarse.speed_cm_min) / 3
    if not trajectories:
        return FastTrajectories(speed, coarse.time_s, np.empty(0), np.empty(0))
    position = (4 * fine.position_m[:, ::2] - coarse.position_m) / 3
    return FastTrajectories(speed, coarse.time_s, position, coarse.charge_c)


def fast_speeds(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: FloatArray,
    frequency_hz: float,
    duration_s: float,
    step_s: float | None = None,
    extrapolate: bool = True,
) -> FloatArray:
    """Speeds (n_gaits,) in cm/min of the reduced model for a batch of gaits from rest.

    Inputs are trusted (``simulate.simulate_speeds`` validates them and bounds the memory).
    The integrator is second order in the step. By default the run is made on two grids,
    ``h`` and ``2 h``, and combined by Richardson extrapolation, ``(4 S_h - S_2h) / 3``, which
    removes the h^2 error term (``tests/dynamics/test_fast.py`` checks that it lands well
    closer to a fine-step run than a single run at 2 h does).

    Args:
        model: the chain.
        phases_deg: (n_gaits, n_a) or (n_a,) drive phases (deg), bodies then legs.
        amplitude_v: (n_a,) or (n_gaits, n_a) drive amplitudes (V), positive.
        frequency_hz: drive frequency (Hz).
        duration_s: run length (s).
        step_s: the fine step h (s); default one :data:`STEPS_PER_PERIOD`-th of the drive
            period (0.1 s at 0.05 Hz), adjusted down so that 2 h divides the duration.
        extrapolate: combine the two grids (default) or run once at ``step_s``.
    """
    run = _run(model, phases_deg, amplitude_v, frequency_hz, duration_s, step_s, extrapolate, False)
    return run.speed_cm_min


def fast_trajectories(
    model: ChainModel,
    phases_deg: FloatArray,
    amplitude_v: FloatArray,
    frequency_hz: float,
    duration_s: float,
    step_s: float | None = None,
    extrapolate: bool = True,
) -> FastTrajectories:
    """Like :func:`fast_speeds`, with every gait's positions and charges (on the coarse grid
    2 h when extrapolating, where both runs have samples; memory grows with n_gaits x n_t)."""
    return _run(model, phases_deg, amplitude_v, frequency_hz, duration_s, step_s, extrapolate, True)
