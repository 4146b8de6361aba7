"""The crawler as a chain of lumped masses, springs, dampers and switchable leg friction.

This is the default model of the paper's "Dynamics modeling and parameter estimation" section
(Fig. 4, Fig. 5a2, Eqs. 1-5), turned into numbers. Every modelling choice the paper leaves open
is written here as an assumption:

* **Nodes and masses.** A chain of ``n_b`` bodies (B) has ``n_b + 1`` nodes. The rear node's
  mass is body 1's end mass m1, the front node's the last body's m1, an inner node's the sum of
  its two bodies' inner masses m2 (Table 1 lists m1 and m2 per body actuator; the paper's
  Fig. 5a2 masses m_1..m_n are node masses, a different use of the same letters).
* **Bodies.** Body i carries its damper b_i and spring k_i between nodes i and i+1 and, through
  the force transducer of Eq. 2 (F = alpha/s applied to the current, i.e. F = alpha q), a force
  F_i = alpha q_i that extends it: node i is pushed back, node i+1 forward (Eqs. 3-5).
* **Legs** sit on nodes: a leg before the j-th body (counting from zero) sits on node j, so
  LBBL has legs on nodes 0 and 2 and LBLBL on nodes 0, 1 and 2. Two adjacent legs (LL) would
  share a node and are refused.
* **Leg friction** (assumption, after the paper's "variable damping elements" c_i): a viscous
  coefficient ``c = c_closed (c_open_frac + (1 - c_open_frac) g)`` with
  ``g = (1 - tanh(q_leg / (grip_width_frac C_leg A_leg))) / 2``: a leg charged negatively grips
  (the paper reverses the polarity to close the gripper), an open leg keeps ``c_open_frac = 0.05``
  of its grip. ``c_closed`` is the Table 1 c of the adjacent body (the mean of the two bodies'
  for an inner node). ``C_leg`` here is the leg's nominal capacitance, so the switching
  threshold is a fixed property of the gripper even when the plant degrades C.
* **A node without a leg** drags on the tube with a constant ``idle_friction_frac = 0.1`` of body
  1's c (assumption: the bare joint touches the tube lightly).
* **Coulomb bound with normal load** (issue 18; science-review §4.2). The grippers are the
  robot's only contacts with the tube, so they carry its weight: each leg's share
  ``leg_weight_n`` follows the lever rule (a node's weight goes to the nearest leg on each side,
  split by node distance; outside the outermost legs, all to the end leg). A closed gripper adds
  its normal force ``grip_force_n`` (its blocked force at the paper's 3 V and 0.05 Hz; the
  gripper's force per charge is taken equal to the bodies' alpha, an assumption of low
  confidence: the same wall, material and coupling, another ring). A leg's friction force is
  bounded by ``mu N``, ``N = leg_weight_n + g grip_force_n``: the regularised law
  ``f = -F tanh(c v / F)`` of ``electrical.py``, whose limit for F -> infinity (or
  ``friction_coefficient = inf``) is the viscous model above. ``mu = 0.3`` is an assumption
  (wet plated ionomer on a polymer tube, 0.1-0.5; measure it with a tilt test). The simulators
  carry the bound; whether a design crawls at all is the quasi-static Coulomb balance of
  ``grip.py``, which uses the same bound.

Actuator order everywhere: bodies rear to front, then legs rear to front (the paper's Table 2
columns). Units are SI throughout.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.calibration import CALIBRATED_ALPHA
from ipmcfab.dynamics.drive import DEFAULT_AMPLITUDE_V as _PAPER_AMPLITUDE_V
from ipmcfab.dynamics.drive import DEFAULT_FREQUENCY_HZ as _PAPER_FREQUENCY_HZ
from ipmcfab.errors import SpecError
from ipmcfab.parameters import RobotParameters, measured_parameters
from ipmcfab.specs.robot import RobotSpec, validate_chain

if TYPE_CHECKING:
    from ipmcfab.estimate.calibration_file import Calibration
    from ipmcfab.estimate.robot import RobotEstimate

__all__ = [
    "ChainModel",
    "chain_model",
    "model_for_robot",
    "estimated_model",
    "actuator_names",
    "validate_chain",
    "check_chain_length",
    "MAX_CHAIN_MODULES",
    "C_OPEN_FRAC",
    "GRIP_WIDTH_FRAC",
    "IDLE_FRICTION_FRAC",
    "FRICTION_COEFFICIENT",
    "GRAVITY_M_S2",
    "leg_weight_shares",
]

FloatArray = NDArray[np.float64]

#: Fraction of the closed-grip friction an open leg keeps (assumption, issue 5 default model).
C_OPEN_FRAC = 0.05
#: Width of the grip switch as a fraction of the leg's full charge C A (assumption, issue 5).
GRIP_WIDTH_FRAC = 0.1
#: Friction of a node without a leg, as a fraction of body 1's c (assumption, issue 5).
IDLE_FRICTION_FRAC = 0.1
#: Friction coefficient mu between a gripper and the tube. assumption: a wet, Pt-plated ionomer
#: on a polymer or glass tube; 0.1-0.5 is the plausible range (no measurement in the paper).
FRICTION_COEFFICIENT = 0.3
#: Standard gravity (m/s^2), for the legs' share of the robot's weight.
GRAVITY_M_S2 = 9.80665
#: Most modules in a chain. assumption: the paper's robots have 4 and 5 modules and Table 1
#: measures 3 bodies and 3 legs (longer chains reuse them); the fast simulator's work grows with
#: the square of the bodies, so 24 modules is already several times the cost of LBLBL per gait.
MAX_CHAIN_MODULES = 24


def check_chain_length(chain: str) -> str:
    """Return ``chain`` if it has at most :data:`MAX_CHAIN_MODULES` modules.

    Raises:
        SpecError: a longer chain (field ``chain``).
    """
    if len(chain) > MAX_CHAIN_MODULES:
        raise SpecError(
            f"chain of {len(chain)} modules: at most {MAX_CHAIN_MODULES} are simulated (the "
            "paper's robots have 4 and 5)",
            field="chain",
        )
    return chain


def _leg_nodes(chain: str) -> tuple[int, ...]:
    """Node index of each leg, rear to front: the number of bodies before it."""
    nodes = []
    bodies_seen = 0
    for letter in chain:
        if letter == "B":
            bodies_seen += 1
        else:
            nodes.append(bodies_seen)
    return tuple(nodes)


def actuator_names(chain: str | ChainModel) -> list[str]:
    """Names of the actuators in the order every phase vector uses.

    Bodies rear to front, then legs rear to front: ``LBBL`` gives
    ``["body 1", "body 2", "leg 1", "leg 2"]`` (the paper's Table 2 calls LBBL's front leg
    "leg 3" because it is Table 1's third leg actuator; here legs are numbered along the chain).
    """
    text = chain.chain if isinstance(chain, ChainModel) else validate_chain(chain)
    n_bodies, n_legs = text.count("B"), text.count("L")
    return [f"body {i + 1}" for i in range(n_bodies)] + [f"leg {i + 1}" for i in range(n_legs)]


def leg_weight_shares(node_mass_kg: FloatArray, leg_nodes: tuple[int, ...]) -> FloatArray:
    """(n_l,) mass (kg) each leg carries: the lever rule along the chain.

    The grippers are the only contacts with the tube. A leg's own node goes to it; a node
    between two legs is split between them in inverse proportion to its distance from each
    (a rigid beam on two supports, nodes equally spaced); a node beyond the outermost leg goes
    to that leg (assumption: the overhang rests on it).
    """
    mass = np.asarray(node_mass_kg, dtype=float)
    share = np.zeros(len(leg_nodes))
    if not leg_nodes:
        return share
    nodes = np.asarray(leg_nodes)
    for j, m in enumerate(mass):
        right = int(np.searchsorted(nodes, j))
        if right < len(nodes) and nodes[right] == j:
            share[right] += m
        elif right == 0:
            share[0] += m
        elif right == len(nodes):
            share[-1] += m
        else:
            a, b = nodes[right - 1], nodes[right]
            share[right - 1] += m * (b - j) / (b - a)
            share[right] += m * (j - a) / (b - a)
    return share


def _readonly(values: Any) -> FloatArray:
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array


#: The ChainModel fields that hold one physical value per actuator or node (the plant scatters
#: these from one robot to its twin).
PHYSICAL_FIELDS = (
    "resistance_ohm",
    "capacitance_f",
    "alpha_n_per_c",
    "node_mass_kg",
    "damping_n_s_per_m",
    "stiffness_n_per_m",
    "node_friction_n_s_per_m",
)


@dataclass(frozen=True, eq=False)
class ChainModel:
    """Every number the simulators need, in SI, for one robot.

    Attributes (shapes: ``n_a`` actuators = ``n_b`` bodies then ``n_l`` legs, ``n`` nodes):
        chain: the module letters, rear to front (``"LBBL"``).
        resistance_ohm: (n_a,) actuator R (Eq. 1).
        capacitance_f: (n_a,) actuator C (Eq. 1).
        alpha_n_per_c: (n_b,) force per charge of each body (Eq. 2), N/C.
        node_mass_kg: (n,) lumped node masses.
        damping_n_s_per_m: (n_b,) b_i between nodes i and i+1.
        stiffness_n_per_m: (n_b,) k_i between nodes i and i+1.
        node_friction_n_s_per_m: (n,) c_closed of a leg node, the constant c of a bare node.
        leg_nodes: (n_l,) node index of each leg.
        grip_capacitance_f: (n_l,) the C that sets each leg's switching threshold (nominal).
        c_open_frac: friction an open leg keeps, as a fraction of its c_closed.
        grip_width_frac: switch width as a fraction of the leg's C A.
        source: where the parameters came from.
        friction_coefficient: mu of the legs' Coulomb bound (``inf``: the viscous model).
        leg_weight_n: (n_l,) each leg's share of the robot's weight (N); default the lever
            rule on the node masses (:func:`leg_weight_shares`).
        grip_force_n: (n_l,) a closed gripper's normal force on the tube (N); default the
            bodies' mean alpha times the leg's charge amplitude at 3 V and 0.05 Hz.
    """

    chain: str
    resistance_ohm: FloatArray
    capacitance_f: FloatArray
    alpha_n_per_c: FloatArray
    node_mass_kg: FloatArray
    damping_n_s_per_m: FloatArray
    stiffness_n_per_m: FloatArray
    node_friction_n_s_per_m: FloatArray
    leg_nodes: tuple[int, ...]
    grip_capacitance_f: FloatArray
    c_open_frac: float = C_OPEN_FRAC
    grip_width_frac: float = GRIP_WIDTH_FRAC
    source: str = ""
    friction_coefficient: float = FRICTION_COEFFICIENT
    leg_weight_n: FloatArray | None = None
    grip_force_n: FloatArray | None = None

    def __post_init__(self) -> None:
        n_b, n_l = self.n_bodies, self.n_legs
        if self.leg_weight_n is None and self.node_mass_kg.shape == (n_b + 1,):
            weights = leg_weight_shares(self.node_mass_kg, self.leg_nodes) * GRAVITY_M_S2
            object.__setattr__(self, "leg_weight_n", _readonly(weights))
        if self.grip_force_n is None and self.capacitance_f.shape == (n_b + n_l,):
            object.__setattr__(self, "grip_force_n", _readonly(self._paper_grip_force()))
        expected = {
            "resistance_ohm": (self.resistance_ohm, n_b + n_l),
            "capacitance_f": (self.capacitance_f, n_b + n_l),
            "alpha_n_per_c": (self.alpha_n_per_c, n_b),
            "node_mass_kg": (self.node_mass_kg, n_b + 1),
            "damping_n_s_per_m": (self.damping_n_s_per_m, n_b),
            "stiffness_n_per_m": (self.stiffness_n_per_m, n_b),
            "node_friction_n_s_per_m": (self.node_friction_n_s_per_m, n_b + 1),
            "grip_capacitance_f": (self.grip_capacitance_f, n_l),
        }
        for name, (values, size) in expected.items():
            if values.shape != (size,):
                raise SpecError(f"{name} must have shape ({size},), got {values.shape}", field=name)
            if not np.all(np.isfinite(values)) or not np.all(values > 0):
                raise SpecError(
                    f"{name} must be positive and finite, got {values.tolist()}", field=name
                )
        if len(self.leg_nodes) != n_l:
            raise SpecError(
                f"leg_nodes must list {n_l} nodes, got {self.leg_nodes}", field="leg_nodes"
            )
        if not 0 < self.c_open_frac <= 1:
            raise SpecError(
                f"c_open_frac must be in (0, 1], got {self.c_open_frac}", field="c_open_frac"
            )
        if not self.grip_width_frac > 0:
            raise SpecError(
                f"grip_width_frac must be positive, got {self.grip_width_frac}",
                field="grip_width_frac",
            )
        if not self.friction_coefficient > 0:  # inf is allowed: the viscous limit
            raise SpecError(
                f"friction_coefficient must be positive, got {self.friction_coefficient}",
                field="friction_coefficient",
            )
        for name in ("leg_weight_n", "grip_force_n"):
            values = getattr(self, name)
            if values is None or values.shape != (n_l,):
                raise SpecError(f"{name} must have shape ({n_l},)", field=name)
            if not np.all(np.isfinite(values)) or not np.all(values >= 0):
                raise SpecError(
                    f"{name} must be non-negative and finite, got {values.tolist()}", field=name
                )

    def _paper_grip_force(self) -> FloatArray:
        """Each gripper's blocked force at the paper's drive: mean body alpha x its charge
        amplitude ``C A / sqrt(1 + (w R C)^2)`` at 3 V and 0.05 Hz (N)."""
        n_b = self.n_bodies
        r, c = self.resistance_ohm[n_b:], self.capacitance_f[n_b:]
        omega = 2 * np.pi * _PAPER_FREQUENCY_HZ
        charge = c * _PAPER_AMPLITUDE_V / np.sqrt(1.0 + (omega * r * c) ** 2)
        return float(np.mean(self.alpha_n_per_c)) * charge

    @property
    def n_bodies(self) -> int:
        """Number of bodies (B)."""
        return self.chain.count("B")

    @property
    def n_legs(self) -> int:
        """Number of legs (L)."""
        return self.chain.count("L")

    @property
    def n_nodes(self) -> int:
        """Number of nodes, ``n_bodies + 1``."""
        return self.n_bodies + 1

    @property
    def n_actuators(self) -> int:
        """Number of actuators (length of a phase vector)."""
        return self.n_bodies + self.n_legs

    @property
    def time_constant_s(self) -> FloatArray:
        """(n_a,) each actuator's own RC (s)."""
        return self.resistance_ohm * self.capacitance_f

    @property
    def total_mass_kg(self) -> float:
        """The robot's mass (kg), the sum of the node masses."""
        return float(self.node_mass_kg.sum())

    @property
    def leg_mask(self) -> NDArray[np.bool_]:
        """(n,) True where a node carries a leg."""
        mask = np.zeros(self.n_nodes, dtype=bool)
        mask[list(self.leg_nodes)] = True
        return mask

    def with_alpha(self, alpha_n_per_c: float | FloatArray) -> ChainModel:
        """Return a copy with every body's alpha set to ``alpha_n_per_c`` (N/C)."""
        alpha = np.broadcast_to(np.asarray(alpha_n_per_c, dtype=float), (self.n_bodies,))
        # The grippers' force per charge is the bodies' (module docstring): it follows alpha.
        assert self.grip_force_n is not None
        grip = self.grip_force_n * float(np.mean(alpha) / np.mean(self.alpha_n_per_c))
        return self.replace(alpha_n_per_c=alpha, grip_force_n=grip)

    def with_friction_coefficient(self, mu: float) -> ChainModel:
        """Return a copy with the legs' friction coefficient ``mu`` (``inf``: viscous only)."""
        return self.replace(friction_coefficient=float(mu))

    def replace(self, **changes: Any) -> ChainModel:
        """Return a copy with the named fields changed (arrays are copied read-only)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        fields.update(changes)
        for name, value in fields.items():
            if isinstance(value, np.ndarray) or (
                isinstance(value, list | tuple) and name != "leg_nodes"
            ):
                fields[name] = _readonly(value)
        return ChainModel(**fields)


def chain_model(params: RobotParameters, alpha_n_per_c: float = CALIBRATED_ALPHA) -> ChainModel:
    """Build the chain model of a robot from its actuator parameters (SI).

    Args:
        params: every body and leg, rear to front (``measured_parameters`` or an estimate).
        alpha_n_per_c: force per transferred charge of every body (N/C); default the value
            calibrated to the paper's 2.9 cm/min
            (:data:`~ipmcfab.dynamics.calibration.CALIBRATED_ALPHA`).

    Returns:
        The :class:`ChainModel`; nodes, masses and frictions follow the module docstring.
    """
    if not (np.isfinite(alpha_n_per_c) and alpha_n_per_c > 0):
        raise SpecError(
            f"alpha_n_per_c must be positive, got {alpha_n_per_c}", field="alpha_n_per_c"
        )
    chain = check_chain_length(validate_chain(params.chain))
    bodies, legs = params.bodies, params.legs
    n_b = len(bodies)
    m1 = np.array([b.end_mass_kg for b in bodies])
    m2 = np.array([b.inner_mass_kg for b in bodies])
    mass = np.empty(n_b + 1)
    mass[0], mass[-1] = m1[0], m1[-1]
    mass[1:-1] = m2[:-1] + m2[1:]
    c_body = np.array([b.friction_n_s_per_m for b in bodies])
    # c_closed of each node: the adjacent body's c, the mean of the two for an inner node.
    c_node = np.empty(n_b + 1)
    c_node[0], c_node[-1] = c_body[0], c_body[-1]
    c_node[1:-1] = 0.5 * (c_body[:-1] + c_body[1:])
    leg_nodes = _leg_nodes(chain)
    bare = np.ones(n_b + 1, dtype=bool)
    bare[list(leg_nodes)] = False
    c_node[bare] = IDLE_FRICTION_FRAC * c_body[0]
    electrical = [b.electrical for b in bodies] + [leg.electrical for leg in legs]
    return ChainModel(
        chain=chain,
        resistance_ohm=_readonly([e.resistance_ohm for e in electrical]),
        capacitance_f=_readonly([e.capacitance_f for e in electrical]),
        alpha_n_per_c=_readonly(np.full(n_b, float(alpha_n_per_c))),
        node_mass_kg=_readonly(mass),
        damping_n_s_per_m=_readonly([b.damping_n_s_per_m for b in bodies]),
        stiffness_n_per_m=_readonly([b.stiffness_n_per_m for b in bodies]),
        node_friction_n_s_per_m=_readonly(c_node),
        leg_nodes=leg_nodes,
        grip_capacitance_f=_readonly([leg.electrical.capacitance_f for leg in legs]),
        source=params.source,
    )


def model_for_robot(
    robot_spec: RobotSpec | str,
    spec_path: str | Path | None = None,
    alpha_n_per_c: float = CALIBRATED_ALPHA,
    calibration: str | Path | Calibration | None = None,
) -> ChainModel:
    """The chain model of a robot spec (or of a bare chain string such as ``"LBBL"``).

    ``parameters = "measured"`` takes Table 1 (``measured_parameters``), with the spec's
    ``body_actuators`` / ``leg_actuators`` if given; ``parameters = "estimate"`` asks
    ``ipmcfab.estimate.estimate_robot(spec, spec_path)`` for parameters estimated from the
    printed parts (dynamics itself never looks at geometry).

    ``calibration`` (a file of ``ipmcfab calibrate`` or a loaded one) means the estimate: the
    robot's parts are estimated with the calibrated constants, whatever the spec's
    ``parameters`` say (Table 1 has nothing to calibrate), and alpha is then the estimate's
    own, from the calibration's coupling, so alpha and C come from the same constants
    (science-review §1.5) instead of the alpha fitted with Table 1's C.
    """
    if isinstance(robot_spec, str):
        chain = check_chain_length(validate_chain(robot_spec))
        if calibration is None:
            return chain_model(measured_parameters(chain), alpha_n_per_c)
        robot_spec = RobotSpec(kind="robot", name=chain.lower(), chain=chain)
    chain = check_chain_length(validate_chain(robot_spec.chain))
    if robot_spec.parameters == "measured" and calibration is None:
        params = measured_parameters(chain, robot_spec.body_actuators, robot_spec.leg_actuators)
        return chain_model(params, alpha_n_per_c)
    return estimated_model(robot_spec, spec_path, alpha_n_per_c, calibration)[0]


def estimated_model(
    robot_spec: RobotSpec,
    spec_path: str | Path | None = None,
    alpha_n_per_c: float = CALIBRATED_ALPHA,
    calibration: str | Path | Calibration | None = None,
) -> tuple[ChainModel, RobotEstimate]:
    """The chain model of a robot estimated from its parts, and that estimate.

    alpha is ``alpha_n_per_c`` without a calibration, the estimate's own with one (see
    :func:`model_for_robot`).
    """
    # Estimated parameters come from the printed parts' geometry: only this function loads
    # the estimators (and the geometry package), so a measured robot never does.
    from ipmcfab.estimate.calibration_file import load_calibration
    from ipmcfab.estimate.robot import estimate_robot

    if isinstance(calibration, str | Path):
        calibration = load_calibration(calibration)
    estimate = estimate_robot(robot_spec, spec_path, calibration=calibration)
    if calibration is None:
        return chain_model(estimate.parameters, alpha_n_per_c), estimate
    alpha = estimate.body.alpha_n_per_c
    if alpha is None:  # estimate_robot refuses a body that is not a linear actuator
        raise SpecError(f"body {robot_spec.body!r} has no alpha", field="body")
    return chain_model(estimate.parameters, alpha), estimate
