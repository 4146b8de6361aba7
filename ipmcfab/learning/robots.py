"""The one place where learning meets the dynamics package: robots as gait objectives.

A robot is named like every other spec (a preset such as ``crawler-lbbl``, a path to a robot
TOML, or a bare chain such as ``LBBL``). Its simulated speed (``simulate_speeds``, the paper's
dynamics model) is the "model" objective; the simulated robot with stiction, noise and
degradation (``RobotPlant``) is the "plant".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import ipmcfab.dynamics as dynamics
from ipmcfab.errors import SpecError
from ipmcfab.learning.objective import GaitObjective, full_phases
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import load_spec
from ipmcfab.specs.robot import RobotSpec

__all__ = [
    "RobotModel",
    "load_robot",
    "model_objective",
    "PlantObjective",
    "plant_objective",
    "AMPLITUDE_V",
    "FREQUENCY_HZ",
    "DURATION_S",
]

FloatArray = NDArray[np.float64]

#: Drive of every evaluation: the paper's 3 V, 0.05 Hz (dynamics' default) for 60 s (the
#: paper's evaluation length on the robot, "Experiment results").
AMPLITUDE_V = 3.0
FREQUENCY_HZ = 0.05
DURATION_S = 60.0


def _dyn(name: str) -> Any:
    """A public entry point of ``ipmcfab.dynamics``."""
    found = getattr(dynamics, name, None)
    if found is None:
        raise SpecError(
            f"ipmcfab.dynamics has no {name}: this installation's dynamics is incomplete"
        )
    return found


@dataclass(frozen=True)
class RobotModel:
    """A robot's chain model and the names of its actuators (bodies, then legs)."""

    name: str
    model: Any
    actuators: tuple[str, ...]


def load_robot(robot: str) -> RobotModel:
    """Load a robot preset name, robot TOML path or chain string (``LBBL``).

    Raises:
        SpecError: unknown robot, invalid spec or chain.
    """
    text = str(robot).strip()
    if text and set(text.upper()) <= {"L", "B"} and not Path(text).exists():
        model = _dyn("model_for_robot")(text.upper())
        name = text.upper()
    else:
        path = find_preset(text)
        spec = load_spec(RobotSpec, path)
        model = _dyn("model_for_robot")(spec, path)
        name = spec.name
    return RobotModel(name=name, model=model, actuators=tuple(_dyn("actuator_names")(model)))


def model_objective(robot: RobotModel) -> GaitObjective:
    """The simulated speed of ``robot`` as a gait objective over its free phases (noise-free)."""
    simulate_speeds = _dyn("simulate_speeds")
    model = robot.model

    def speed(phases: FloatArray) -> FloatArray:
        return np.asarray(
            simulate_speeds(model, phases, AMPLITUDE_V, FREQUENCY_HZ, DURATION_S), dtype=float
        )

    return GaitObjective(speed, len(robot.actuators) - 1, 0.0, robot.actuators[1:])


@dataclass(frozen=True)
class PlantObjective:
    """The plant: ``measure`` runs trials on one (degrading, noisy) robot in order; ``score``
    is the same robot's noise-free speed while fresh, used only to score recommendations;
    ``fresh`` is that as a :class:`GaitObjective` (for a grid optimum)."""

    measure: Callable[[FloatArray], FloatArray]
    score: Callable[[FloatArray], FloatArray]
    fresh: GaitObjective


def plant_objective(robot: RobotModel, robot_seed: int = 0) -> PlantObjective:
    """A simulated robot with stiction, noise and degradation (``dynamics.RobotPlant``).

    ``robot_seed`` picks the physical robot (its actuator scatter) and its noise sequence; a
    second plant with the same seed that never runs gives the fresh, noise-free speeds.
    """
    plant_cls = _dyn("RobotPlant")
    plant = plant_cls(robot.model, seed=robot_seed)
    fresh = plant_cls(robot.model, seed=robot_seed)

    def measure(free: FloatArray) -> FloatArray:
        phases = full_phases(free)
        return np.array([float(plant.run(p, AMPLITUDE_V, DURATION_S)) for p in phases])

    def fresh_speed(phases: FloatArray) -> FloatArray:
        return np.array([float(fresh.expected_speed(p, AMPLITUDE_V, DURATION_S)) for p in phases])

    objective = GaitObjective(fresh_speed, len(robot.actuators) - 1, 0.0, robot.actuators[1:])
    return PlantObjective(measure=measure, score=objective.true_speed, fresh=objective)
