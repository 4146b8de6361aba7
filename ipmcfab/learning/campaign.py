"""Optimisation campaigns on a real robot: ask/tell trials that never lose a measurement.

A campaign is a folder. ``campaign.json`` (written once, atomically) holds the settings and the
robot; ``log.jsonl`` (see :mod:`ipmcfab.learning.campaign_log`) holds every event, and the state
of the campaign is nothing but a replay of that log:

- ``suggest`` picks the direction of the next trial (toward the origin, as the paper alternated
  to keep the robot centred, paper "Experiment results and discussion"), rebuilds that
  direction's optimiser by telling a freshly seeded one every recorded trial in order, asks it
  for a gait, and logs the suggestion. Asking again before recording returns the logged one.
- ``record`` logs the measured speed of the pending trial (fsynced before it reports success).

The paper learned one gait per direction (its Table 3 lists a leftward and a rightward gait),
so each direction has its own optimiser and data. Body 1's phase is the reference (0 deg) and
is not optimised. Every ``reference_every``-th trial re-runs the best gait measured so far in
its direction, so the drift of the actuators can be seen (and a time-aware optimiser learns
from it).
"""

from __future__ import annotations

import datetime as dt
import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, ValidationError

from ipmcfab.errors import CampaignError, DataError, SpecError
from ipmcfab.io import atomic_write_text
from ipmcfab.learning.campaign_log import LOG_NAME, append_record, read_log, writer_lock
from ipmcfab.learning.waveforms import drive_waveforms, waveforms_csv
from ipmcfab.measure.speed import read_positions_csv, speed_from_positions
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import Spec, format_validation_error, load_spec
from ipmcfab.specs.robot import RobotSpec

__all__ = [
    "CONFIG_NAME",
    "AskTellOptimizer",
    "CampaignConfig",
    "Suggestion",
    "Trial",
    "CampaignState",
    "Direction",
    "resolve_robot",
    "new_campaign",
    "load_campaign",
    "suggest_trial",
    "record_trial",
    "direction_sign",
    "replay_optimizer",
    "write_trial_waveforms",
]

CONFIG_NAME = "campaign.json"
Direction = Literal["right", "left"]
FloatArray = NDArray[np.float64]


class AskTellOptimizer(Protocol):
    """What a campaign needs of an optimiser (maximisation, inputs = phases of actuators 2..n)."""

    def ask(self) -> FloatArray:
        """Return the next input to evaluate, (d,)."""
        ...

    def tell(self, x: FloatArray, y: float) -> None:
        """Record the measured value ``y`` at input ``x`` (d,)."""
        ...


#: Builds a fresh, seeded optimiser for one direction of a campaign.
OptimizerFactory = Callable[["CampaignConfig", Direction], AskTellOptimizer]


class CampaignConfig(Spec):
    """Settings of a campaign, stored in ``campaign.json``."""

    kind: Literal["campaign"] = "campaign"
    version: Literal[1] = 1
    robot: RobotSpec = Field(description="The robot, copied in so the campaign is self-contained.")
    actuators: tuple[str, ...] = Field(description="Actuator names in drive order.")
    method: Literal["bo", "bo-residual", "pg"] = Field(default="bo")
    prior: Literal["none", "model", "sim"] = Field(default="none")
    target_cm_min: float | None = Field(
        default=None, gt=0, description="Known reachable speed for PI; None = best observed."
    )
    time_aware: bool = Field(default=False, description="Forget old trials (timeaware module).")
    epsilon: float | None = Field(
        default=None, gt=0, lt=1, description="Fixed forgetting rate; None = learned."
    )
    trial_s: float = Field(default=60.0, gt=0, le=3600, description="Length of one trial (s).")
    seed: int = Field(default=0, ge=0)
    amplitude_v: float = Field(default=3.0, gt=0, le=10, description="Drive amplitude (V).")
    frequency_hz: float = Field(default=0.05, gt=0, le=10, description="Drive frequency (Hz).")
    reference_every: int = Field(
        default=10, ge=0, description="Re-run the best gait every K-th trial (0 = never)."
    )
    created_utc: str = Field(default="", description="When the campaign was created.")

    @property
    def n_inputs(self) -> int:
        """Optimised inputs: the phases of every actuator but body 1."""
        return len(self.actuators) - 1


@dataclass(frozen=True)
class Suggestion:
    """A pending trial.

    Attributes:
        index: trial number (0-based, over both directions).
        direction: "right" (+x) or "left" (-x).
        kind: "explore" (from the optimiser) or "reference" (re-run of the best gait).
        phases_deg: (n_actuators,) phases, body 1 first at 0.
        amplitude_v: (n_actuators,) amplitudes.
    """

    index: int
    direction: Direction
    kind: Literal["explore", "reference"]
    phases_deg: FloatArray
    amplitude_v: FloatArray


@dataclass(frozen=True)
class Trial:
    """A recorded trial: a :class:`Suggestion` plus what was measured.

    Attributes:
        speed_cm_min: speed in the trial's direction (negative if it went the other way).
        displacement_mm: signed displacement along +x during the trial.
        source: "manual" or "track:<file>".
    """

    index: int
    direction: Direction
    kind: Literal["explore", "reference"]
    phases_deg: FloatArray
    amplitude_v: FloatArray
    speed_cm_min: float
    displacement_mm: float
    source: str
    recorded_utc: str


@dataclass(frozen=True)
class CampaignState:
    """A campaign rebuilt from its folder.

    Attributes:
        folder: the campaign folder.
        config: its settings.
        trials: recorded trials in order.
        pending: the suggested, not yet recorded trial, if any.
        problems: what the log reader skipped (see :func:`~.campaign_log.read_log`).
    """

    folder: Path
    config: CampaignConfig
    trials: tuple[Trial, ...]
    pending: Suggestion | None
    problems: tuple[str, ...]

    @property
    def position_mm(self) -> float:
        """Position along +x relative to where the campaign started (sum of displacements)."""
        return float(sum(t.displacement_mm for t in self.trials))

    def trials_in(self, direction: Direction) -> tuple[Trial, ...]:
        """The recorded trials run in ``direction``, in order."""
        return tuple(t for t in self.trials if t.direction == direction)

    def best(self, direction: Direction) -> Trial | None:
        """The trial with the highest measured speed in ``direction`` (first one on ties)."""
        trials = self.trials_in(direction)
        if not trials:
            return None
        return trials[int(np.argmax([t.speed_cm_min for t in trials]))]


def direction_sign(direction: Direction) -> int:
    """+1 for "right" (+x in the camera image), -1 for "left"."""
    return 1 if direction == "right" else -1


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="seconds")


def resolve_robot(name_or_path: str) -> RobotSpec:
    """A robot spec from a preset name, a TOML path, or a bare chain such as ``LBBL``.

    Raises:
        SpecError: unknown robot, invalid spec.
    """
    try:
        path = find_preset(name_or_path)
    except SpecError:
        if re.fullmatch(r"[LBlb]+", name_or_path):
            return RobotSpec(kind="robot", name=name_or_path.lower(), chain=name_or_path)
        raise
    return load_spec(RobotSpec, path)


def new_campaign(folder: str | Path, config: CampaignConfig) -> CampaignState:
    """Create a campaign folder with ``campaign.json`` and an empty log.

    Raises:
        CampaignError: the folder already holds a campaign or other files.
    """
    folder = Path(folder)
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise CampaignError(
            f"{folder} already exists and is not an empty folder: choose a new campaign folder "
            "(a campaign is never overwritten)"
        )
    folder.mkdir(parents=True, exist_ok=True)
    if not config.created_utc:
        config = config.model_copy(update={"created_utc": _now()})
    text = json.dumps(config.model_dump(mode="json"), indent=2, sort_keys=True) + "\n"
    atomic_write_text(folder / CONFIG_NAME, text)
    (folder / LOG_NAME).touch()
    return load_campaign(folder)


def _load_config(folder: Path) -> CampaignConfig:
    path = folder / CONFIG_NAME
    if not folder.is_dir():
        raise CampaignError(f"{folder}: no such campaign folder (create it with campaign new)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CampaignError(f"{path}: missing; {folder} is not a campaign folder") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CampaignError(f"{path}: unreadable campaign settings ({exc})") from None
    try:
        return CampaignConfig.model_validate(data)
    except ValidationError as exc:
        raise CampaignError(f"{path}: {format_validation_error(exc)}") from None


def _floats(record: dict[str, Any], key: str, n: int, where: str) -> FloatArray:
    values = np.asarray(record.get(key), dtype=float)
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise CampaignError(f"{where}: '{key}' must be {n} finite numbers")
    return values


def load_campaign(folder: str | Path) -> CampaignState:
    """Rebuild a campaign from ``campaign.json`` and its log (no optimiser is involved).

    Raises:
        CampaignError: not a campaign folder, or a log whose records contradict each other.
    """
    folder = Path(folder)
    config = _load_config(folder)
    contents = read_log(folder / LOG_NAME)
    n = len(config.actuators)
    trials: list[Trial] = []
    pending: Suggestion | None = None
    for number, record in enumerate(contents.records, start=1):
        where = f"{folder / LOG_NAME}: line {number}"
        try:
            index = int(record["trial"])
            direction = record["direction"]
            kind = record["kind"]
        except (KeyError, TypeError, ValueError):
            raise CampaignError(f"{where}: record lacks trial, direction or kind") from None
        if direction not in ("right", "left") or kind not in ("explore", "reference"):
            raise CampaignError(f"{where}: unknown direction {direction!r} or kind {kind!r}")
        phases = _floats(record, "phases_deg", n, where)
        amplitude = _floats(record, "amplitude_v", n, where)
        if record["type"] == "suggest":
            if index != len(trials):
                raise CampaignError(
                    f"{where}: suggestion for trial {index}, expected {len(trials)}"
                )
            pending = Suggestion(index, direction, kind, phases, amplitude)
        elif record["type"] == "trial":
            if pending is None or index != pending.index:
                raise CampaignError(f"{where}: trial {index} was recorded without a suggestion")
            try:
                speed = float(record["speed_cm_min"])
                displacement = float(record["displacement_mm"])
            except (KeyError, TypeError, ValueError):
                message = f"{where}: trial lacks speed_cm_min or displacement_mm"
                raise CampaignError(message) from None
            trials.append(
                Trial(
                    index,
                    direction,
                    kind,
                    phases,
                    amplitude,
                    speed,
                    displacement,
                    str(record.get("source", "manual")),
                    str(record.get("utc", "")),
                )
            )
            pending = None
        else:
            raise CampaignError(f"{where}: unknown record type {record['type']!r}")
    return CampaignState(folder, config, tuple(trials), pending, contents.problems)


def _next_direction(state: CampaignState) -> Direction:
    # Toward the origin: right of it (x > 0) -> run left, otherwise run right.
    return "left" if state.position_mm > 0 else "right"


def replay_optimizer(
    state: CampaignState, direction: Direction, factory: OptimizerFactory
) -> AskTellOptimizer:
    """A fresh optimiser for ``direction`` told every recorded trial of it, in order.

    Reference re-runs are told too unless the method is policy gradient, whose finite
    differences only make sense for the perturbations it asked for itself.
    """
    optimizer = factory(state.config, direction)
    for trial in state.trials_in(direction):
        if trial.kind == "reference" and state.config.method == "pg":
            continue
        optimizer.tell(trial.phases_deg[1:].copy(), trial.speed_cm_min)
    return optimizer


def suggest_trial(
    folder: str | Path,
    factory: OptimizerFactory | None = None,
) -> tuple[CampaignState, Suggestion]:
    """Return the pending trial, or choose, log and return the next one.

    Args:
        folder: the campaign folder.
        factory: optimiser builder (default:
            :func:`ipmcfab.learning.campaign_optimizers.make_optimizer`).

    Returns:
        The state before the suggestion and the suggestion.

    Raises:
        CampaignError: locked by another process, or a damaged campaign.
    """
    folder = Path(folder)
    _load_config(folder)
    with writer_lock(folder):
        state = load_campaign(folder)
        if state.pending is not None:
            return state, state.pending
        config = state.config
        direction = _next_direction(state)
        index = len(state.trials)
        best = state.best(direction)
        every = config.reference_every
        if every > 0 and (index + 1) % every == 0 and best is not None:
            kind: Literal["explore", "reference"] = "reference"
            phases = best.phases_deg.copy()
        else:
            if factory is None:
                from ipmcfab.learning.campaign_optimizers import make_optimizer

                factory = make_optimizer
            kind = "explore"
            x = np.asarray(replay_optimizer(state, direction, factory).ask(), dtype=float)
            if x.shape != (config.n_inputs,) or not np.all(np.isfinite(x)):
                raise CampaignError(f"optimiser returned {x!r}, expected {config.n_inputs} phases")
            phases = np.concatenate([[0.0], np.mod(x, 360.0)])
        amplitude = np.full(len(config.actuators), config.amplitude_v)
        suggestion = Suggestion(index, direction, kind, phases, amplitude)
        record = {
            "type": "suggest",
            "trial": index,
            "direction": direction,
            "kind": kind,
            "phases_deg": phases.tolist(),
            "amplitude_v": amplitude.tolist(),
            "utc": _now(),
        }
        append_record(folder / LOG_NAME, record, read_log(folder / LOG_NAME))
    return state, suggestion


def write_trial_waveforms(
    state: CampaignState, suggestion: Suggestion, path: str | Path, sample_rate_hz: float
) -> Path:
    """Write the drive voltages of ``suggestion`` as CSV for a DAQ (atomically).

    Columns: ``time_s`` then ``<actuator>_v`` per actuator in drive order, over one trial.
    """
    config = state.config
    waves = drive_waveforms(
        suggestion.phases_deg,
        suggestion.amplitude_v,
        config.frequency_hz,
        config.trial_s,
        sample_rate_hz,
        names=config.actuators,
    )
    return atomic_write_text(path, waveforms_csv(waves))


def _measure(
    direction: Direction,
    trial_s: float,
    speed_cm_min: float | None,
    track: Path | None,
    start_s: float | None,
) -> tuple[float, float, str]:
    """(speed in the trial's direction cm/min, displacement along +x mm, source)."""
    sign = direction_sign(direction)
    if track is not None:
        series = read_positions_csv(track)
        result = speed_from_positions(series.time_s, series.position_mm[:, 0], start_s, trial_s)
        return sign * result.speed_cm_per_min, result.displacement_mm, f"track:{track.name}"
    speed = float(speed_cm_min) if speed_cm_min is not None else float("nan")
    return speed, sign * speed * trial_s / 60.0 * 10.0, "manual"


def record_trial(
    folder: str | Path,
    speed_cm_min: float | None = None,
    track: str | Path | None = None,
    trial: int | None = None,
    start_s: float | None = None,
) -> tuple[Trial, bool]:
    """Record the measured result of the pending trial (fsynced before returning).

    Args:
        folder: the campaign folder.
        speed_cm_min: measured speed in the trial's direction (negative if it went backwards).
        track: alternatively, a positions CSV (``ipmcfab track``); the speed is the displacement
            along the trial's direction over ``trial_s`` from ``start_s`` (default: the first
            sample), divided by ``trial_s``.
        trial: the trial number the measurement belongs to. If given and that trial is already
            recorded with the same measurement, nothing is written and ``(trial, False)``
            returns, so a retried command never records a trial twice.
        start_s: where the trial starts in the positions' clock (with ``track``).

    Returns:
        The recorded trial and whether it was written now.

    Raises:
        CampaignError: no pending trial, a wrong trial number, locked, damaged campaign.
        DataError: a bad speed or positions file.
    """
    folder = Path(folder)
    track_path = None if track is None else Path(track)
    if (speed_cm_min is None) == (track_path is None):
        raise DataError("give exactly one of --speed-cm-min and --track")
    if speed_cm_min is not None and not np.isfinite(speed_cm_min):
        raise DataError(f"--speed-cm-min must be a finite number, got {speed_cm_min}")
    if trial is not None and trial < 0:
        raise DataError(f"--trial must be >= 0, got {trial}")
    _load_config(folder)
    with writer_lock(folder):
        state = load_campaign(folder)
        trial_s = state.config.trial_s
        if trial is not None and trial < len(state.trials):
            done = state.trials[trial]
            again = _measure(done.direction, trial_s, speed_cm_min, track_path, start_s)[0]
            if np.isclose(done.speed_cm_min, again, rtol=1e-9, atol=1e-12):
                return done, False
            raise CampaignError(
                f"trial {trial} is already recorded with {done.speed_cm_min:g} cm/min, not "
                f"{again:g}: a recorded trial is never changed"
            )
        pending = state.pending
        if pending is None:
            raise CampaignError(
                f"{folder}: no pending trial to record: run 'ipmcfab campaign suggest {folder}' "
                "and run the trial first"
            )
        if trial is not None and trial != pending.index:
            raise CampaignError(f"--trial {trial} is not the pending trial ({pending.index})")
        speed, displacement, source = _measure(
            pending.direction, trial_s, speed_cm_min, track_path, start_s
        )
        recorded = Trial(
            pending.index,
            pending.direction,
            pending.kind,
            pending.phases_deg,
            pending.amplitude_v,
            speed,
            displacement,
            source,
            _now(),
        )
        record = {
            "type": "trial",
            "trial": recorded.index,
            "direction": recorded.direction,
            "kind": recorded.kind,
            "phases_deg": recorded.phases_deg.tolist(),
            "amplitude_v": recorded.amplitude_v.tolist(),
            "speed_cm_min": recorded.speed_cm_min,
            "displacement_mm": recorded.displacement_mm,
            "source": source,
            "utc": recorded.recorded_utc,
        }
        append_record(folder / LOG_NAME, record, read_log(folder / LOG_NAME))
    return recorded, True
