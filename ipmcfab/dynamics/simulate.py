"""Public entry points of the simulators: speeds for many gaits, a trajectory for one.

``simulate_speeds`` is what optimisers call (the fast reduced model of ``fast.py``, batched);
``simulate`` returns a :class:`Trajectory` from either simulator for plots and checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.dynamics.calibration import PAPER_LBBL_PHASES_DEG, PAPER_SPEED_CM_MIN
from ipmcfab.dynamics.chain import ChainModel, actuator_names, model_for_robot
from ipmcfab.dynamics.drive import DEFAULT_DRIVE, Drive, check_memory
from ipmcfab.dynamics.fast import STEPS_PER_PERIOD, fast_speeds, fast_trajectories, peak_bytes
from ipmcfab.errors import SpecError

__all__ = [
    "Trajectory",
    "simulate_speeds",
    "simulate",
    "check_gaits",
    "check_speeds_job",
    "MAX_REFERENCE_PERIODS",
    "MAX_REFERENCE_SAMPLES",
    "MAX_GAIT_STEPS",
    "calibrate_alpha",
]

FloatArray = NDArray[np.float64]

#: Longest reference run, in drive periods. assumption: the reference is the check on the fast
#: simulator, not a workhorse; Radau's cost grows faster than the run (measured on this 2-core
#: machine: 3 periods 1.7 s, 30 periods 108 s; ``benchmarks/dynamics.py --ceilings``), so 12
#: periods (4x the paper's 60 s at 0.05 Hz, ~4 s of CPU) keep it well under a minute.
MAX_REFERENCE_PERIODS = 12.0
#: Most gaits x fine time steps of one ``simulate_speeds`` call. assumption: a ceiling on time,
#: not memory (chunks bound that): the fast simulator does ~3e6 fine gait-steps per CPU second
#: here (4096 gaits of the paper's 60 s run in ~0.9 s; ``benchmarks/dynamics.py --ceilings``),
#: so 5e8 is about three minutes.
MAX_GAIT_STEPS = 5e8
#: Most output samples of one reference run (each is 2 n + n_a floats; 10^5 is ~10 MB).
MAX_REFERENCE_SAMPLES = 100_000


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


def check_gaits(model: ChainModel, phases_deg: ArrayLike, drive: Drive) -> FloatArray:
    """Validate a batch of gaits for ``model``: phases (n_gaits, n_a) in degrees.

    Raises:
        SpecError: wrong number of phases or non-finite values, naming the field.
    """
    phases = np.asarray(phases_deg, dtype=float)
    if phases.ndim == 1:
        phases = phases[None, :]
    names = ", ".join(actuator_names(model))
    if phases.ndim != 2 or phases.shape[1] != model.n_actuators:
        raise SpecError(
            f"phases_deg: {model.chain} needs {model.n_actuators} phases per gait ({names}), "
            f"got {phases.shape[-1] if phases.ndim == 2 else np.shape(phases_deg)}",
            field="phases_deg",
        )
    if not np.all(np.isfinite(phases)):
        raise SpecError(
            "phases_deg: every phase must be a finite number of degrees", field="phases_deg"
        )
    drive.amplitudes(model.n_actuators, names)
    return phases


def check_speeds_job(
    model: ChainModel, n_gaits: int, drive: Drive, step_s: float | None = None
) -> None:
    """Refuse a :func:`simulate_speeds` call too big to run, before anything is allocated.

    Raises:
        SpecError: a bad step, more work than :data:`MAX_GAIT_STEPS`, or more memory than
            :data:`~ipmcfab.dynamics.drive.MAX_SIMULATION_BYTES` (one gait must fit; more are
            simulated in smaller chunks).
    """
    if step_s is not None and not (np.isfinite(step_s) and step_s > 0):
        raise SpecError(
            f"step_s must be a positive number of seconds, got {step_s}", field="step_s"
        )
    f, t = drive.frequency_hz, drive.duration_s
    n_bytes, chunk = peak_bytes(model, n_gaits, f, t, step_s)
    check_memory(
        n_bytes,
        f"the fast simulator ({chunk} gait{'s' if chunk != 1 else ''} at a time)",
        "duration_s x frequency_hz",
    )
    step = step_s if step_s is not None else 1.0 / (f * STEPS_PER_PERIOD)
    work = n_gaits * t / step
    if work > MAX_GAIT_STEPS:
        raise SpecError(
            f"{n_gaits} gaits of {t:g} s at a {step:.3g} s step are {work:.3g} gait-steps, more "
            f"than the {MAX_GAIT_STEPS:.3g} (about three minutes) one call may take: fewer gaits, "
            "or lower duration_s x frequency_hz",
            field="duration_s",
        )


def simulate_speeds(
    model: ChainModel,
    phases_deg: ArrayLike,
    drive: Drive = DEFAULT_DRIVE,
    step_s: float | None = None,
) -> FloatArray:
    """Crawling speeds of many gaits at once (the fast simulator), from rest.

    Args:
        model: the chain (``chain_model`` / ``model_for_robot``).
        phases_deg: (n_gaits, n_actuators) drive phases in degrees, bodies rear to front then
            legs rear to front; a single (n_actuators,) gait is accepted too.
        drive: amplitude, frequency and length of the runs (default the paper's).
        step_s: the fast simulator's fine time step (s); default 1/200 of the drive period.

    Returns:
        (n_gaits,) speeds in cm/min (mean node displacement over the duration; positive is
        towards the front).

    Raises:
        SpecError: bad phases, or a run that would need more memory than a run may take.
    """
    phases = check_gaits(model, phases_deg, drive)
    check_speeds_job(model, phases.shape[0], drive, step_s)
    f, t = drive.frequency_hz, drive.duration_s
    amplitude = drive.amplitudes(model.n_actuators)
    return fast_speeds(model, phases, amplitude, f, t, step_s)


def _node_names(model: ChainModel) -> tuple[str, ...]:
    legs = {node: i for i, node in enumerate(model.leg_nodes)}
    return tuple(
        f"node {j + 1}" + (f" (leg {legs[j] + 1})" if j in legs else "")
        for j in range(model.n_nodes)
    )


def _reference(model: ChainModel, phases: FloatArray, drive: Drive, n_samples: int) -> Trajectory:
    if drive.periods > MAX_REFERENCE_PERIODS:
        raise SpecError(
            f"duration_s x frequency_hz = {drive.periods:.3g} drive periods is more than the "
            f"{MAX_REFERENCE_PERIODS:g} the reference simulator runs (its cost grows faster "
            "than the run; the fast simulator has no such limit): shorten duration_s",
            field="duration_s",
        )
    if not 2 <= n_samples <= MAX_REFERENCE_SAMPLES:
        raise SpecError(
            f"n_samples must be within 2-{MAX_REFERENCE_SAMPLES}, got {n_samples}",
            field="n_samples",
        )
    # The reference (scipy.integrate) is imported when asked for: the fast path, which
    # estimate's grip check and the optimisers take, does not pay for it.
    from ipmcfab.dynamics.reference import simulate_reference

    ref = simulate_reference(
        model,
        phases,
        drive.amplitudes(model.n_actuators),
        drive.frequency_hz,
        drive.duration_s,
        time_s=np.linspace(0.0, drive.duration_s, n_samples),
    )
    names = tuple(actuator_names(model))
    return Trajectory(
        ref.time_s,
        ref.position_m,
        ref.charge_c,
        ref.speed_cm_min,
        _node_names(model),
        names,
        "reference",
    )


def simulate(
    model: ChainModel,
    phases_deg: ArrayLike,
    drive: Drive = DEFAULT_DRIVE,
    method: Literal["fast", "reference"] = "fast",
    n_samples: int = 601,
) -> Trajectory:
    """Simulate one gait and return its trajectory.

    Args:
        model: the chain.
        phases_deg: (n_actuators,) phases in degrees.
        drive: amplitude, frequency and length of the run (default the paper's).
        method: ``"fast"`` (reduced model) or ``"reference"`` (Radau on Eq. 6, at most
            :data:`MAX_REFERENCE_PERIODS` drive periods).
        n_samples: samples of the reference output (the fast one returns its grid).

    Returns:
        A :class:`Trajectory`.
    """
    if method not in ("fast", "reference"):
        raise SpecError(f"method must be 'fast' or 'reference', got {method!r}", field="method")
    phases = check_gaits(model, phases_deg, drive)
    if phases.shape[0] != 1:
        raise SpecError(
            f"phases_deg: simulate takes one gait, got {phases.shape[0]}", field="phases_deg"
        )
    if method == "reference":
        return _reference(model, phases[0], drive, n_samples)
    f, t = drive.frequency_hz, drive.duration_s
    n_bytes, _ = peak_bytes(model, 1, f, t, trajectories=True)
    check_memory(n_bytes, "the fast simulator's trajectory", "duration_s x frequency_hz")
    fast = fast_trajectories(model, phases, drive.amplitudes(model.n_actuators), f, t)
    return Trajectory(
        fast.time_s,
        fast.position_m[0],
        fast.charge_c[0],
        float(fast.speed_cm_min[0]),
        _node_names(model),
        tuple(actuator_names(model)),
        "fast",
    )


def calibrate_alpha(
    rtol: float = 1e-11, method: Literal["fast", "reference"] = "reference"
) -> float:
    """Recompute alpha (N/C) so that the paper's LBBL gait gives 2.9 cm/min (``calibration.py``).

    The viscous model is linear in alpha, so one run at alpha = 1 N/C gives it; the legs'
    Coulomb bound (which does not scale with alpha) makes it very slightly nonlinear, so the
    estimate is corrected once by a run at it (the correction is ~1e-6 for the paper's robot).

    Args:
        rtol: the reference solver's relative tolerance.
        method: ``"reference"`` (Radau on the full model) or ``"fast"``.
    """
    if method not in ("fast", "reference"):
        raise SpecError(f"method must be 'fast' or 'reference', got {method!r}", field="method")
    from ipmcfab.dynamics.reference import simulate_reference

    phases = np.array(PAPER_LBBL_PHASES_DEG)

    def speed(alpha: float) -> float:
        model = model_for_robot("LBBL", alpha_n_per_c=alpha)
        if method == "reference":
            return simulate_reference(model, phases, rtol=rtol).speed_cm_min
        return float(simulate_speeds(model, phases)[0])

    first = PAPER_SPEED_CM_MIN / speed(1.0)
    return first * PAPER_SPEED_CM_MIN / speed(first)
