"""Resolving the ROBOT a user names: a robot spec file, a preset name, or a bare chain."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ipmcfab.dynamics.calibration import CALIBRATED_ALPHA
from ipmcfab.dynamics.chain import ChainModel, model_for_robot, validate_chain
from ipmcfab.errors import SpecError
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import load_spec, load_toml
from ipmcfab.specs.robot import RobotSpec

__all__ = ["LoadedRobot", "load_robot"]


@dataclass(frozen=True)
class LoadedRobot:
    """A robot ready to simulate: its name, model and the spec file it came from (if any)."""

    name: str
    model: ChainModel
    spec_path: Path | None
    parameters: str


def load_robot(robot: str, alpha_n_per_c: float = CALIBRATED_ALPHA) -> LoadedRobot:
    """Load ``robot``: a robot spec file, a preset name (``crawler-lbbl``) or a chain (``LBBL``).

    A bare chain uses the measured Table 1 parameters with the paper's actuator choice.

    Raises:
        SpecError: not a robot spec, an invalid spec, or an invalid chain.
    """
    try:
        path = find_preset(robot)
    except SpecError as exc:
        if not robot.strip().isalpha():
            raise
        try:
            chain = validate_chain(robot)
        except SpecError as chain_error:
            reason = str(chain_error).split(": ", 1)[-1]
            raise SpecError(
                f"ROBOT {robot!r}: not a chain ({reason}) and not a robot preset or file "
                f"({str(exc).split(': ', 1)[-1]})"
            ) from None
        return LoadedRobot(
            chain, model_for_robot(chain, alpha_n_per_c=alpha_n_per_c), None, "measured"
        )
    kind = load_toml(path).get("kind")
    if kind != "robot":
        raise SpecError(
            f"{path}: kind = {kind!r} is not a robot spec; give a robot preset or file "
            "(kind = 'robot') or a chain such as LBBL"
        )
    spec = load_spec(RobotSpec, path)
    model = model_for_robot(spec, path, alpha_n_per_c=alpha_n_per_c)
    return LoadedRobot(spec.name, model, path, spec.parameters)
