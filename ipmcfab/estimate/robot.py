"""A robot's actuator parameters, measured (Table 1) or estimated from its parts.

:func:`robot_parameters` is what the dynamics call for a robot spec: with
``parameters = "measured"`` the paper's Table 1 (``measured_parameters``), with
``parameters = "estimate"`` the estimates of the robot's body and leg parts, so the dynamics
never import geometry.

How the chain places the estimated parts (nodes numbered rear to front, 0..n_bodies): a leg
in the chain sits on the node after the bodies before it. Body ``i`` spans nodes ``i`` and
``i+1``; its m1 holds the leg on its chain-end node (rear for the first body, front for the
last), its m2 half of the leg on its inner node (see :mod:`ipmcfab.estimate.mechanics`). For a
body between two inner nodes (chains of three or more bodies) the two inner legs are averaged
into m2, since the chain model gives each body one m2. Its c is the friction of its adjacent
leg part (one leg part serves every leg of the robot).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from ipmcfab.errors import SpecError
from ipmcfab.estimate.constants import ElectromechanicalConstants, load_constants
from ipmcfab.estimate.part_estimate import PartEstimate, estimate_part
from ipmcfab.geometry.part import Part
from ipmcfab.parameters import BodyParameters, RobotParameters, measured_parameters
from ipmcfab.specs.robot import RobotSpec

if TYPE_CHECKING:
    from ipmcfab.estimate.calibration_file import Calibration

__all__ = [
    "RobotEstimate",
    "leg_nodes",
    "body_placements",
    "estimate_robot",
    "robot_parameters",
    "part_material",
    "resolve_part_ref",
    "robot_parameter_draws",
]

DEFAULT_MATERIAL = "xr-resin"


@dataclass(frozen=True)
class RobotEstimate:
    """The estimates of a robot's two parts and the parameters they give its chain.

    body_constants, leg_constants : the constants each part was estimated with.
    """

    body: PartEstimate
    leg: PartEstimate
    parameters: RobotParameters
    body_constants: ElectromechanicalConstants
    leg_constants: ElectromechanicalConstants


def leg_nodes(chain: str) -> tuple[int, ...]:
    """Return the node index (0 = rear) of each leg of ``chain``, rear to front."""
    nodes, bodies = [], 0
    for letter in chain:
        if letter == "B":
            bodies += 1
        else:
            nodes.append(bodies)
    return tuple(nodes)


def resolve_part_ref(ref: str, spec_path: str | Path | None) -> str:
    """Return ``ref`` as a path when it names a file next to the robot spec, else unchanged.

    The same rule as the geometry's robot loader: a file relative to the robot spec (with or
    without its ``.toml``), else a preset name.
    """
    if spec_path is not None:
        candidate = Path(spec_path).parent / ref
        if candidate.is_file():
            return str(candidate)
        if candidate.suffix != ".toml" and candidate.with_suffix(".toml").is_file():
            return str(candidate.with_suffix(".toml"))
    return ref


def part_material(part: Part) -> str:
    """Return the material a part's spec names (``material`` field), or XR resin."""
    name = getattr(part.spec, "material", None)
    return name if isinstance(name, str) and name else DEFAULT_MATERIAL


def _load_part(ref: str, spec_path: str | Path | None) -> Part:
    from ipmcfab.geometry import load_input

    loaded = load_input(resolve_part_ref(ref, spec_path), ())
    if not isinstance(loaded, Part):
        raise SpecError(f"{ref!r} is a robot, not a part: name a body or leg part")
    return loaded


def body_placements(chain: str) -> tuple[tuple[bool, float], ...]:
    """Return, for each body rear to front, (a leg on its chain-end node, its inner leg share).

    The share is the fraction of one leg's mass its inner node(s) carry, averaged over two
    inner nodes (see the module docstring).
    """
    n_bodies = chain.count("B")
    on_node = set(leg_nodes(chain))
    result = []
    for i in range(n_bodies):
        nodes = (i, i + 1)
        end_has_leg = any(n in on_node for n in nodes if n in (0, n_bodies))
        inner = [n for n in nodes if n not in (0, n_bodies)]
        result.append((end_has_leg, sum(n in on_node for n in inner) / max(len(inner), 1)))
    return tuple(result)


def _chain_bodies(chain: str, body: PartEstimate, leg: PartEstimate) -> tuple[BodyParameters, ...]:
    # One leg part on every node: the inner share scales that leg's mass.
    return tuple(
        body.to_body_parameters(
            end_leg=leg if end_has_leg else None,
            inner_leg_mass_kg=inner_share * leg.mass_kg,
            friction_n_s_per_m=leg.friction_n_s_per_m,
        )
        for end_has_leg, inner_share in body_placements(chain)
    )


def estimate_robot(
    robot: RobotSpec,
    spec_path: str | Path | None = None,
    material: str | None = None,
    parts: tuple[Part, Part] | None = None,
    calibration: str | Path | Calibration | None = None,
) -> RobotEstimate:
    """Estimate the robot's body and leg parts and build its chain's parameters.

    spec_path : the robot spec's file, to resolve part paths relative to it.
    material : override the material the parts' specs name.
    parts : the (body, leg) parts when already built (``geometry.load_robot``), else loaded.
    calibration : a calibration (``ipmcfab calibrate``) applied to the material constants.
    """
    body_part, leg_part = parts or (
        _load_part(robot.body, spec_path),
        _load_part(robot.leg, spec_path),
    )
    body_constants = load_constants(material or part_material(body_part), (), calibration)
    leg_constants = load_constants(material or part_material(leg_part), (), calibration)
    body = estimate_part(body_part, body_constants)
    leg = estimate_part(leg_part, leg_constants)
    if body.stiffness is None:
        raise SpecError(f"body: part {robot.body!r} is a {body.kind}, not a linear actuator")
    if leg.friction_n_s_per_m is None:
        raise SpecError(f"leg: part {robot.leg!r} is a {leg.kind}, not a gripper")
    bodies = _chain_bodies(robot.chain, body, leg)
    legs = tuple(leg.to_leg_parameters() for _ in range(robot.n_legs))
    parameters = RobotParameters(
        chain=robot.chain, bodies=bodies, legs=legs, source=f"estimate: {body.name}, {leg.name}"
    )
    return RobotEstimate(
        body=body,
        leg=leg,
        parameters=parameters,
        body_constants=body_constants,
        leg_constants=leg_constants,
    )


def robot_parameters(
    robot: RobotSpec,
    spec_path: str | Path | None = None,
    source: Literal["measured", "estimate"] | None = None,
    calibration: str | Path | Calibration | None = None,
) -> RobotParameters:
    """Return the parameters of every actuator of ``robot``, rear to front.

    source : "measured" (Table 1, with the spec's body_actuators / leg_actuators) or
    "estimate" (from the robot's parts); default the spec's own ``parameters``.
    calibration : for "estimate", a calibration applied to the material constants.
    """
    chosen = source or robot.parameters
    if chosen == "measured":
        return measured_parameters(robot.chain, robot.body_actuators, robot.leg_actuators)
    if chosen == "estimate":
        return estimate_robot(robot, spec_path, calibration=calibration).parameters
    raise SpecError(f"parameters: unknown source {chosen!r}: use 'measured' or 'estimate'")


def robot_parameter_draws(
    estimate: RobotEstimate, n: int, seed: int = 0
) -> list[tuple[RobotParameters, list[float]]]:
    """``n`` draws of the robot's chain parameters (and each body's alpha, N/C) from the
    uncertainty of the constants (``ipmcfab.estimate.bands``: a calibration's covariance, else
    the material's ranges); the same seed gives the same draws, and both parts of one material
    are drawn together.
    """
    from ipmcfab.estimate.bands import (
        body_row_samples,
        draw_constants,
        evaluate_part,
        leg_row_samples,
        part_terms,
        robot_parameters_from_rows,
    )

    chain = estimate.parameters.chain
    body = evaluate_part(
        part_terms(estimate.body, estimate.body_constants),
        draw_constants(estimate.body_constants, n, seed),
    )
    leg = evaluate_part(
        part_terms(estimate.leg, estimate.leg_constants),
        draw_constants(estimate.leg_constants, n, seed),
    )
    bodies = tuple(
        body_row_samples(body, leg if end else None, share, leg)
        for end, share in body_placements(chain)
    )
    legs = tuple(leg_row_samples(leg) for _ in range(chain.count("L")))
    out = []
    for i in range(n):
        params, alpha = robot_parameters_from_rows(
            chain, bodies, legs, i, f"{estimate.parameters.source} (draw {i})"
        )
        out.append((params, [float(a) for a in alpha]))
    return out
