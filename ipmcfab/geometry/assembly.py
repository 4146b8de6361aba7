"""A crawling robot assembled from its parts along the tube (paper Fig. 3, Fig. 5a).

Assembly frame (mm): the tube axis is X (rear to front), the tube centred on Y = Z = 0. Bodies
(linear actuators) ride on top of the legs: each is flipped over (pockets facing down, so its
printed top face rests on the grippers at Z = outer radius) with its major axis along X.
Legs (grippers) stand around the tube with their ring axis along X and their protrusion
pointing up (+Z) into a body's pocket. Bodies follow one another with ``module_gap_mm``
between end blocks; each leg plugs into the rear pocket of the body ahead of it, or, at the
front of the chain, into the front pocket of the body behind it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ipmcfab.errors import SpecError
from ipmcfab.geometry.part import Part
from ipmcfab.specs.robot import RobotSpec
from ipmcfab.specs.shapes import GripperSpec, LinearActuatorSpec

__all__ = ["Assembly", "assemble_robot", "check_fit", "BODY", "LEG"]

BODY, LEG = "body", "leg"

#: Gripper print frame -> assembly: print z (ring axis) -> X, print x -> Y, print y -> Z.
_LEG_ROTATION = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
#: Actuator print frame -> assembly: turned over about X (pockets face down).
_BODY_ROTATION = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class Assembly:
    """A robot: its spec, its distinct parts, and one placed module per chain letter.

    spec : the robot spec. parts : ``{"body": Part, "leg": Part}`` (only those the chain uses).
    modules : rear to front, (letter "L" or "B", part key, (4, 4) transform print -> assembly).
    info : layout facts (tube diameter, module positions, overall length), mm.
    """

    spec: RobotSpec
    parts: dict[str, Part]
    modules: list[tuple[str, str, np.ndarray]]
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The robot's name."""
        return self.spec.name


def check_fit(body: LinearActuatorSpec, leg: GripperSpec, source: str) -> None:
    """Raise :class:`SpecError` unless the leg's protrusion is made for the body's pocket."""
    for field_name in ("pocket_width_mm", "pocket_depth_mm", "pocket_height_mm"):
        body_value, leg_value = getattr(body, field_name), getattr(leg, field_name)
        if abs(body_value - leg_value) > 1e-9:
            raise SpecError(
                f"{source}: leg {leg.name!r} has {field_name} = {leg_value:g} but body "
                f"{body.name!r} has {field_name} = {body_value:g}: set {field_name} = "
                f"{body_value:g} in the leg spec (its protrusion is that plus interference_mm)"
            )


def _transform(rotation: np.ndarray, translation: tuple[float, float, float]) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def assemble_robot(spec: RobotSpec, body: Part, leg: Part, source: str = "robot") -> Assembly:
    """Place the modules of ``spec.chain`` along the tube.

    body, leg : parts generated from a :class:`LinearActuatorSpec` and a :class:`GripperSpec`.
    source : names the robot file in errors. Returns the :class:`Assembly`.
    """
    if not isinstance(body.spec, LinearActuatorSpec):
        raise SpecError(f"{source}: body must be a linear_actuator shape, got {body.kind!r}")
    if spec.n_legs and not isinstance(leg.spec, GripperSpec):
        raise SpecError(f"{source}: leg must be a gripper shape, got {leg.kind!r}")
    body_spec: LinearActuatorSpec = body.spec
    chain = spec.chain
    half_length = body_spec.a_mm + body_spec.block_length_mm
    pocket_offset = body_spec.a_mm + body_spec.block_length_mm / 2
    outer_radius = 0.0
    if spec.n_legs:
        leg_spec: GripperSpec = leg.spec
        check_fit(body_spec, leg_spec, source)
        outer_radius = leg_spec.outer_radius_mm
    body_z = outer_radius + body_spec.height_mm
    body_x: dict[int, float] = {}
    cursor = 0.0
    for index, letter in enumerate(chain):
        if letter == "B":
            body_x[index] = cursor + half_length
            cursor += 2 * half_length + spec.module_gap_mm
    modules: list[tuple[str, str, np.ndarray]] = []
    positions: list[float] = []
    for index, letter in enumerate(chain):
        if letter == "B":
            x = body_x[index]
            modules.append(("B", BODY, _transform(_BODY_ROTATION, (x, 0.0, body_z))))
        else:
            ahead = [i for i in body_x if i > index]
            pocket_x = body_x[min(ahead)] - pocket_offset if ahead else None
            if pocket_x is None:
                pocket_x = body_x[max(body_x)] + pocket_offset
            x = pocket_x - leg_spec.protrusion_depth_mm / 2
            modules.append(("L", LEG, _transform(_LEG_ROTATION, (x, 0.0, 0.0))))
        positions.append(x)
    parts = {BODY: body}
    if spec.n_legs:
        parts[LEG] = leg
    info: dict[str, Any] = {
        "tube_axis": "x",
        "module_x_mm": positions,
        "length_mm": cursor - spec.module_gap_mm,
        "tube_diameter_mm": leg_spec.tube_diameter_mm if spec.n_legs else None,
        "body_z_mm": body_z,
    }
    return Assembly(spec=spec, parts=parts, modules=modules, info=info)
