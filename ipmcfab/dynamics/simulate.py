"""Public entry points of the simulators: speeds for many gaits, a trajectory for one.

``simulate_speeds`` is what optimisers call (the fast reduced model of ``fast.py``, batched);
``simulate`` returns a :class:`Trajectory` from either simulator for plots and checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.dynamics.chain import ChainModel, actuator_names
from ipmcfab.dynamics.fast import simulate_fast
from ipmcfab.dynamics.reference import simulate_reference
from ipmcfab.errors import SpecError

__all__ = [
    "Trajectory",
    "simulate_speeds",
    "simulate",
    "check_gaits",
    "DEFAULT_AMPLITUDE_V",
    "DEFAULT_FREQUENCY_HZ",
    "DEFAULT_DURATION_S",
    "MAX_DRIVE_PERIODS",
]

FloatArray = NDArray[np.float64]

#: The paper's 3 V drive signals.
DEFAULT_AMPLITUDE_V = 3.0
#: 0.05 Hz: where the paper's gripper reaches full displacement (assumption of issue 5).
DEFAULT_FREQUENCY_HZ = 0.05
#: The paper's 60 s evaluations on the robot.
DEFAULT_DURATION_S = 60.0
#: assumption: the fast simulator takes 200 steps per drive period and keeps whole time series,
#: so memory grows with duration x frequency (10^4 periods: ~0.7 GB, ~11 s for one gait);
#: beyond this a run would exhaust memory instead of answering. The paper's runs are 3 periods.
MAX_DRIVE_PERIODS = 10_000


@dataclass(frozen=True)
class Trajectory:
    """One simulated run.

    Attributes:
        time_s: (n_t,) sample times.
        position_m: (n_t, n_nodes) node displacements from the start, rear to front.
        charge_c: (n_t, n_actuators) actuator charges (bodies, then legs).
        speed_cm_min: mean node displacement at the end over the duration (cm/min).
        node_names: names of the nodes (``"node 1 (leg 1)"``, ...).
        actuator_names: names of the actuators, in phase order.
        method: ``"fast"`` or ``"reference"``.
    """

    time_s: FloatArray
    position_m: FloatArray
    charge_c: FloatArray
    speed_cm_min: float
    node_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    method: str


def check_gaits(
    model: ChainModel,
    phases_deg: ArrayLike,
    amplitude_v: float | ArrayLike,
    frequency_hz: float,
    duration_s: float,
) -> tuple[FloatArray, FloatArray]:
    """Validate a batch of gaits and return phases (n_gaits, n_a) and amplitudes (same shape).

    Raises:
        SpecError: wrong number of phases, non-finite values, non-positive amplitude,
            frequency or duration, naming the argument.
    """
    phases = np.asarray(phases_deg, dtype=float)
    if phases.ndim == 1:
        phases = phases[None, :]
    names = ", ".join(actuator_names(model))
    if phases.ndim != 2 or phases.shape[1] != model.n_actuators:
        raise SpecError(
            f"phases: {model.chain} needs {model.n_actuators} phases per gait ({names}), "
            f"got {phases.shape[-1] if phases.ndim == 2 else np.shape(phases_deg)}"
        )
    if not np.all(np.isfinite(phases)):
        raise SpecError("phases: every phase must be a finite number of degrees")
    try:
        amplitude = np.broadcast_to(np.asarray(amplitude_v, dtype=float), phases.shape)
    except ValueError:
        raise SpecError(
            f"amplitude_v: give one value, {model.n_actuators} values ({names}) or one row per "
            f"gait, got shape {np.shape(amplitude_v)}"
        ) from None
    if not np.all(np.isfinite(amplitude)) or not np.all(amplitude > 0):
        raise SpecError("amplitude_v: drive amplitudes must be positive volts")
    if not (np.isfinite(frequency_hz) and frequency_hz > 0):
        raise SpecError(f"frequency_hz must be positive, got {frequency_hz}")
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise SpecError(f"duration_s must be positive, got {duration_s}")
    if duration_s * frequency_hz > MAX_DRIVE_PERIODS:
        raise SpecError(
            f"duration_s x frequency_hz = {duration_s * frequency_hz:.3g} drive periods is more "
            f"than {MAX_DRIVE_PERIODS} the simulator can hold in memory: shorten --duration-s "
            "or lower --frequency-hz"
        )
    return phases, amplitude


def simulate_speeds(
    model: ChainModel,
    phases_deg: ArrayLike,
    amplitude_v: float | ArrayLike = DEFAULT_AMPLITUDE_V,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    duration_s: float = DEFAULT_DURATION_S,
    step_s: float | None = None,
) -> FloatArray:
    """Crawling speeds of many gaits at once (the fast simulator), from rest.

    Args:
        model: the chain (``chain_model`` / ``model_for_robot``).
        phases_deg: (n_gaits, n_actuators) drive phases in degrees, bodies rear to front then
            legs rear to front; a single (n_actuators,) gait is accepted too.
        amplitude_v: scalar, (n_actuators,) or (n_gaits, n_actuators) amplitudes (V), > 0.
        frequency_hz: drive frequency (Hz).
        duration_s: run length (s).
        step_s: the fast simulator's fine time step (s); default 1/200 of the drive period.

    Returns:
        (n_gaits,) speeds in cm/min (mean node displacement over the duration; positive is
        towards the front).
    """
    phases, amplitude = check_gaits(model, phases_deg, amplitude_v, frequency_hz, duration_s)
    result = simulate_fast(model, phases, amplitude, frequency_hz, duration_s, step_s)
    return result.speed_cm_min


def _node_names(model: ChainModel) -> tuple[str, ...]:
    legs = {node: i for i, node in enumerate(model.leg_nodes)}
    return tuple(
        f"node {j + 1}" + (f" (leg {legs[j] + 1})" if j in legs else "")
        for j in range(model.n_nodes)
    )


def simulate(
    model: ChainModel,
    phases_deg: ArrayLike,
    amplitude_v: float | ArrayLike = DEFAULT_AMPLITUDE_V,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    duration_s: float = DEFAULT_DURATION_S,
    method: Literal["fast", "reference"] = "fast",
    n_samples: int = 601,
) -> Trajectory:
    """Simulate one gait and return its trajectory.

    Args:
        model: the chain.
        phases_deg: (n_actuators,) phases in degrees.
        amplitude_v: scalar or (n_actuators,) amplitudes (V).
        frequency_hz, duration_s: drive frequency (Hz) and run length (s).
        method: ``"fast"`` (reduced model) or ``"reference"`` (Radau on Eq. 6).
        n_samples: samples of the reference output (the fast one returns its grid).

    Returns:
        A :class:`Trajectory`.
    """
    phases, amplitude = check_gaits(model, phases_deg, amplitude_v, frequency_hz, duration_s)
    if phases.shape[0] != 1:
        raise SpecError(f"phases: simulate takes one gait, got {phases.shape[0]}")
    names = tuple(actuator_names(model))
    if method == "reference":
        ref = simulate_reference(
            model,
            phases[0],
            amplitude[0],
            frequency_hz,
            duration_s,
            time_s=np.linspace(0.0, duration_s, n_samples),
        )
        return Trajectory(
            ref.time_s,
            ref.position_m,
            ref.charge_c,
            ref.speed_cm_min,
            _node_names(model),
            names,
            "reference",
        )
    if method != "fast":
        raise SpecError(f"method must be 'fast' or 'reference', got {method!r}")
    fast = simulate_fast(model, phases, amplitude, frequency_hz, duration_s, trajectories=True)
    return Trajectory(
        fast.time_s,
        fast.position_m[0],
        fast.charge_c[0],
        float(fast.speed_cm_min[0]),
        _node_names(model),
        names,
        "fast",
    )
