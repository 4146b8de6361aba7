"""``ipmcfab estimate``'s library side: estimate a part or a robot named on the command line.

A robot spec (``kind = "robot"``) gives one estimated row per body and leg of its chain and,
side by side, the measured Table 1 rows of the actuators it would use; a part gives its own
row (a lone linear actuator carries a gripper at its end, ``leg``, for m1, b and c, as in the
paper's test with an attached gripper, Fig. 5b2). Every estimated figure carries its 5-95 %
band from the uncertainty of the constants (``ipmcfab.estimate.bands``): a calibration's
covariance when one is given, else the material's documented ranges.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ipmcfab.errors import SpecError
from ipmcfab.estimate.bands import part_band
from ipmcfab.estimate.calibration_file import Calibration, load_calibration
from ipmcfab.estimate.constants import ElectromechanicalConstants, load_constants
from ipmcfab.estimate.part_estimate import PartEstimate, estimate_part
from ipmcfab.estimate.robot import estimate_robot, part_material, resolve_part_ref
from ipmcfab.estimate.table import ParameterRow, parameter_table, part_samples, rows_from_part
from ipmcfab.geometry.part import Part
from ipmcfab.parameters import RobotParameters
from ipmcfab.resources import find_preset
from ipmcfab.specs.base import load_toml

__all__ = ["EstimateReport", "estimate_input", "DEFAULT_LEG"]

#: The leg a lone linear actuator is estimated with (for m1, b and c).
DEFAULT_LEG = "gripper"


@dataclass(frozen=True)
class EstimateReport:
    """What ``ipmcfab estimate`` prints: the estimated parts and a Table-1-like table.

    constants : the constants each part was estimated with (same order as ``parts``).
    parameters : a robot's chain parameters from the estimate (None for a part).
    """

    input: str
    kind: Literal["part", "robot"]
    parts: tuple[PartEstimate, ...]
    rows: tuple[ParameterRow, ...]
    constants: tuple[ElectromechanicalConstants, ...] = ()
    parameters: RobotParameters | None = None

    @property
    def calibration(self) -> str:
        """The provenance of the calibration used, or "" (the material's own constants)."""
        return next((c.calibration for c in self.constants if c.calibration), "")

    def as_dict(self) -> dict[str, Any]:
        """Return the report as a JSON-ready dict (each part with its ``band``, SI)."""
        parts = []
        for i, part in enumerate(self.parts):
            entry = part.as_dict()
            samples = part_samples(part, self.constants[i]) if i < len(self.constants) else None
            entry["band"] = (
                None if samples is None else {k: list(v) for k, v in part_band(samples).items()}
            )
            parts.append(entry)
        return {
            "input": self.input,
            "kind": self.kind,
            "calibration": self.calibration,
            "parts": parts,
            "rows": [r.as_dict() for r in self.rows],
        }


def _load_part(name_or_path: str, overrides: tuple[str, ...]) -> Part:
    from ipmcfab.geometry import load_input

    loaded = load_input(name_or_path, overrides)
    if not isinstance(loaded, Part):
        raise SpecError(f"{name_or_path}: expected a part, got {type(loaded).__name__}")
    return loaded


def estimate_input(
    name_or_path: str,
    overrides: tuple[str, ...] = (),
    material: str | None = None,
    leg: str | None = DEFAULT_LEG,
    calibration: str | Path | Calibration | None = None,
) -> EstimateReport:
    """Estimate the part or robot ``name_or_path`` (a preset name or a spec/mesh path).

    overrides : ``key=value`` overrides of spec fields. material : use this material's constants
    instead of the one the part names. leg : part a lone linear actuator carries (None: none).
    calibration : a calibration file of ``ipmcfab calibrate`` (or a loaded one) applied to the
    material constants.
    """
    if isinstance(calibration, str | Path):
        calibration = load_calibration(calibration)
    path = _spec_path(name_or_path)
    if path is not None and load_toml(path).get("kind") == "robot":
        from ipmcfab.geometry import load_robot

        # The geometry's loader takes body.<field>= / leg.<field>= overrides into the parts.
        assembly = load_robot(path, overrides)
        robot = assembly.spec
        built = (
            assembly.parts["body"],
            assembly.parts.get("leg") or _load_part(resolve_part_ref(robot.leg, path), ()),
        )
        est = estimate_robot(robot, path, material, built, calibration)
        rows = parameter_table(robot, path, material, est)
        return EstimateReport(
            str(name_or_path),
            "robot",
            (est.body, est.leg),
            rows,
            (est.body_constants, est.leg_constants),
            est.parameters,
        )
    part = _load_part(name_or_path, overrides)
    constants = load_constants(material or part_material(part), (), calibration)
    estimate = estimate_part(part, constants)
    leg_estimate = leg_constants = None
    if estimate.stiffness is not None and leg is not None:
        leg_part = _load_part(leg, ())
        leg_constants = load_constants(material or part_material(leg_part), (), calibration)
        leg_estimate = estimate_part(leg_part, leg_constants)
        if leg_estimate.friction_n_s_per_m is None:
            raise SpecError(
                f"leg {leg}: a {leg_part.kind}, not a gripper: name a gripper", field="leg"
            )
    rows = rows_from_part(estimate, leg_estimate, constants, leg_constants)
    if leg_estimate is not None and leg_constants is not None:
        rows += rows_from_part(leg_estimate, constants=leg_constants)
        return EstimateReport(
            str(name_or_path), "part", (estimate, leg_estimate), rows, (constants, leg_constants)
        )
    return EstimateReport(str(name_or_path), "part", (estimate,), rows, (constants,))


def _spec_path(name_or_path: str) -> Path | None:
    """Return the TOML spec ``name_or_path`` names, or None for a mesh file."""
    candidate = Path(name_or_path)
    if candidate.suffix and candidate.suffix.lower() != ".toml":
        return None
    return find_preset(name_or_path)
