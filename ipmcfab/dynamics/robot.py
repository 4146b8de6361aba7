"""Resolving the ROBOT a user names: a robot spec file, a preset name, or a bare chain.

This is the one robot loader: every command and library caller that starts from a name goes
through :func:`load_robot`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ipmcfab.dynamics.calibration import CALIBRATED_ALPHA
from ipmcfab.dynamics.chain import (
    ChainModel,
    actuator_names,
    check_chain_length,
    estimated_model,
    model_for_robot,
    validate_chain,
)
from ipmcfab.errors import SpecError
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import load_spec, load_toml
from ipmcfab.specs.robot import RobotSpec

__all__ = ["LoadedRobot", "load_robot", "robot_spec"]

_CHAIN = re.compile(r"[LBlb]+")


@dataclass(frozen=True)
class LoadedRobot:
    """A robot ready to simulate.

    Attributes:
        name: the spec's name, or the chain for a bare chain.
        model: its chain model.
        spec: the robot spec (a bare chain gets a minimal one, measured parameters).
        spec_path: the spec file it came from, None for a bare chain.
        calibration: the provenance line of the calibration its parts were estimated with,
            or "" (none).
        estimate: the ``ipmcfab.estimate.RobotEstimate`` its parameters came from, None for
            measured parameters.
    """

    name: str
    model: ChainModel
    spec: RobotSpec
    spec_path: Path | None
    calibration: str = ""
    estimate: Any = None

    @property
    def parameters(self) -> str:
        """``"measured"`` (Table 1) or ``"estimate"`` (from the printed parts; always with a
        calibration)."""
        return "estimate" if self.calibration else self.spec.parameters

    @property
    def actuators(self) -> tuple[str, ...]:
        """Actuator names in phase order (bodies, then legs)."""
        return tuple(actuator_names(self.model))


def robot_spec(robot: str) -> tuple[RobotSpec, Path | None]:
    """The spec of ``robot`` (a preset name, a robot TOML, or a chain) and its file.

    A preset or file wins over a chain of the same name; a bare chain gets a minimal spec with
    the measured Table 1 parameters.

    Raises:
        SpecError: not a robot spec, an invalid spec, or neither a file nor a valid chain.
    """
    text = str(robot).strip()
    if _CHAIN.fullmatch(text):
        check_chain_length(text)  # before any file lookup: a 300-letter chain is no file name
    try:
        path = find_preset(text)
    except OSError as exc:  # a name the file system refuses (too long, ...)
        raise SpecError(f"ROBOT {robot!r}: not a robot preset or file ({exc.strerror})") from None
    except SpecError as exc:
        if not text.isalpha():
            raise
        try:
            chain = validate_chain(text)
        except SpecError as chain_error:
            reason = str(chain_error).split(": ", 1)[-1]
            raise SpecError(
                f"ROBOT {robot!r}: not a chain ({reason}) and not a robot preset or file "
                f"({str(exc).split(': ', 1)[-1]})"
            ) from None
        return RobotSpec(kind="robot", name=chain.lower(), chain=chain), None
    kind = load_toml(path).get("kind")
    if kind != "robot":
        raise SpecError(
            f"{path}: kind = {kind!r} is not a robot spec; give a robot preset or file "
            "(kind = 'robot') or a chain such as LBBL"
        )
    return load_spec(RobotSpec, path), path


def load_robot(
    robot: str,
    alpha_n_per_c: float = CALIBRATED_ALPHA,
    calibration: str | Path | None = None,
) -> LoadedRobot:
    """Load ``robot``: a robot spec file, a preset name (``crawler-lbbl``) or a chain (``LBBL``).

    A bare chain uses the measured Table 1 parameters with the paper's actuator choice.
    ``calibration``: a file of ``ipmcfab calibrate``; the robot's parts are then estimated
    with its constants, alpha from its coupling (``chain.model_for_robot``).

    Raises:
        SpecError: not a robot spec, an invalid spec, an invalid chain, or a missing or
            malformed calibration file (field ``calibration``).
    """
    spec, path = robot_spec(robot)
    loaded = None
    provenance = ""
    if calibration is not None:
        from ipmcfab.estimate.calibration_file import load_calibration

        loaded = load_calibration(calibration)
        provenance = loaded.provenance
    name = spec.chain if path is None else spec.name
    if path is None and loaded is None:
        model = model_for_robot(spec.chain, alpha_n_per_c=alpha_n_per_c)
        return LoadedRobot(name, model, spec, None)
    if spec.parameters == "measured" and loaded is None:
        model = model_for_robot(spec, path, alpha_n_per_c=alpha_n_per_c)
        return LoadedRobot(name, model, spec, path)
    model, estimate = estimated_model(spec, path, alpha_n_per_c, loaded)
    return LoadedRobot(name, model, spec, path, provenance, estimate)
