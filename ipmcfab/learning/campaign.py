"""Optimisation campaigns on a real robot: the optimiser's side of ask/tell trials.

The campaign's data live in :mod:`ipmcfab.measure.trials` (settings, a durable log of suggested
and measured trials, a writer lock); this module chooses the trials:

- :func:`suggest_trial` picks the direction of the next trial (toward the origin, as the paper
  alternated to keep the robot centred, paper "Experiment results and discussion"), rebuilds
  that direction's optimiser by telling a freshly seeded one every recorded trial in order
  (:func:`replay_optimizer`), asks it for a gait and logs the suggestion. Asking again before
  recording returns the logged one; the same log and seed always give the same suggestion.
- Every ``reference_every``-th trial re-runs the best gait measured so far in its direction, so
  the drift of the actuators shows (and a time-aware optimiser learns from it).

The paper learned one gait per direction (its Table 3 lists a leftward and a rightward gait),
so each direction has its own optimiser and data. Body 1's phase is the reference (0 deg) and
is not optimised.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from ipmcfab.errors import CampaignError, SpecError
from ipmcfab.io import atomic_write_text
from ipmcfab.learning.waveforms import drive_waveforms, waveforms_csv
from ipmcfab.measure.trial_log import writer_lock
from ipmcfab.measure.trials import (
    CampaignConfig,
    CampaignState,
    Direction,
    Suggestion,
    Trial,
    load_campaign,
    load_config,
    log_suggestion,
    new_campaign,
    next_direction,
    record_trial,
)
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import load_spec
from ipmcfab.specs.robot import RobotSpec

__all__ = [
    "AskTellOptimizer",
    "OptimizerFactory",
    "replay_optimizer",
    "suggest_trial",
    "write_trial_waveforms",
    # the store, re-exported so that one import serves a notebook
    "CampaignConfig",
    "CampaignState",
    "Direction",
    "Suggestion",
    "Trial",
    "load_campaign",
    "new_campaign",
    "record_trial",
    "resolve_robot",
]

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
OptimizerFactory = Callable[[CampaignConfig, Direction], AskTellOptimizer]


def resolve_robot(name_or_path: str) -> RobotSpec:
    """A robot spec from a preset name (``crawler-lbbl``), a TOML path, or a chain (``LBBL``).

    Raises:
        SpecError: unknown robot, or an invalid spec.
    """
    try:
        path = find_preset(name_or_path)
    except SpecError:
        if re.fullmatch(r"[LBlb]+", name_or_path):
            return RobotSpec(kind="robot", name=name_or_path.lower(), chain=name_or_path)
        raise SpecError(
            f"unknown robot {name_or_path!r}: give a robot preset (crawler-lbbl, crawler-lblbl), "
            "a robot TOML file, or a chain of L (leg) and B (body) such as LBBL"
        ) from None
    return load_spec(RobotSpec, path)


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
        The state before the suggestion, and the suggestion.

    Raises:
        CampaignError: locked by another process, or a damaged campaign.
    """
    folder = Path(folder)
    load_config(folder)
    with writer_lock(folder):
        state = load_campaign(folder)
        if state.pending is not None:
            return state, state.pending
        config = state.config
        direction = next_direction(state)
        index = len(state.trials)
        best = state.best(direction)
        every = config.reference_every
        kind: Literal["explore", "reference"]
        if every > 0 and (index + 1) % every == 0 and best is not None:
            kind, phases = "reference", best.phases_deg.copy()
        else:
            if factory is None:
                from ipmcfab.learning.campaign_optimizers import make_optimizer

                factory = make_optimizer
            x = np.asarray(replay_optimizer(state, direction, factory).ask(), dtype=float)
            if x.shape != (config.n_inputs,) or not np.all(np.isfinite(x)):
                raise CampaignError(f"optimiser returned {x!r}, expected {config.n_inputs} phases")
            kind, phases = "explore", np.concatenate([[0.0], np.mod(x, 360.0)])
        amplitude = np.full(len(config.actuators), config.amplitude_v)
        suggestion = Suggestion(index, direction, kind, phases, amplitude)
        log_suggestion(state, suggestion)
    return state, suggestion


def write_trial_waveforms(
    state: CampaignState, suggestion: Suggestion, path: str | Path, sample_rate_hz: float
) -> Path:
    """Write the drive voltages of ``suggestion`` as CSV for a DAQ (atomically).

    Columns: ``time_s`` then ``<actuator>_v`` per actuator in drive order, over one trial of
    the campaign's ``trial_s``, at ``sample_rate_hz``.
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
    try:
        return atomic_write_text(path, waveforms_csv(waves))
    except OSError as exc:
        raise CampaignError(f"{path}: cannot write the waveforms ({exc.strerror})") from None
