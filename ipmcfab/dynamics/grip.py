"""Does a design crawl at all? The quasi-static Coulomb balance of an inchworm stroke.

The chain model's friction is a viscous film bounded by the Coulomb limit ``mu N``
(``electrical.leg_friction_force``). Its viscous forces are tiny (tens of uN at the paper's
speeds) against the robot's weight (tens of mN), so the film alone can never say that a leg
cannot be dragged or cannot hold. On a real tube the legs' contact is Coulomb (science-review
§4.2): a gripper resting on the tube under its share of the weight ``w`` drags with ``mu w``
when open and holds up to ``mu (w + N_grip)`` when closed. One stroke of an inchworm moves the
open legs while a closed one holds, so a design crawls only if, with the same bounds as the
simulators:

* **it does not stall**: some body's force at the drive, ``F_b = alpha q_amp`` (its blocked
  force, ``q_amp = C A / sqrt(1 + (w R C)^2)``), exceeds the drag of the lightest open leg;
  otherwise no leg can be dragged and the bodies strain in place;
* **it does not slip**: some leg, closed, holds the drag of all the others open,
  ``mu (w_l + N_grip,l) >= sum_{m != l} mu w_m``; otherwise whichever leg grips is pulled
  along and the stroke is lost. A chain with fewer than two legs always slips: nothing holds
  it while its one leg is open (the bare nodes carry no weight).

Both are necessary conditions on a horizontal tube, checked on the amplitudes (not on a
gait's timing); the part of the free stroke the drag takes, ``drag / F_b``, is reported too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics.chain import FRICTION_COEFFICIENT, GRAVITY_M_S2, ChainModel
from ipmcfab.dynamics.drive import DEFAULT_DRIVE, Drive
from ipmcfab.dynamics.electrical import GRIP_REFERENCE_V

__all__ = ["GripCheck", "grip_check"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GripCheck:
    """The Coulomb balance of one design at one drive (forces in N).

    Attributes:
        verdict: ``"crawls"``, ``"slips"`` or ``"stalls"`` (a stall is reported first).
        friction_coefficient: mu.
        weight_n: the robot's weight.
        leg_weight_n: (n_l,) each leg's share of it.
        grip_force_n: (n_l,) each closed gripper's normal force at this drive.
        open_drag_n: (n_l,) ``mu w``: what an open leg drags with.
        closed_hold_n: (n_l,) ``mu (w + N_grip)``: what a closed leg holds.
        body_force_n: (n_b,) each body's force ``alpha q_amp`` at this drive.
        hold_margin_n: the best leg's ``closed_hold - sum of the others' open_drag``.
        stroke_loss: the lightest open leg's drag over the strongest body's force.
    """

    verdict: Literal["crawls", "slips", "stalls"]
    friction_coefficient: float
    weight_n: float
    leg_weight_n: FloatArray
    grip_force_n: FloatArray
    open_drag_n: FloatArray
    closed_hold_n: FloatArray
    body_force_n: FloatArray
    hold_margin_n: float
    stroke_loss: float

    @property
    def message(self) -> str:
        """One line in words: the verdict and the forces that decide it."""
        mu = f"mu {self.friction_coefficient:g}"
        if self.open_drag_n.size == 0:
            return "grip: it will slip: without legs nothing grips the tube, so no stroke is held"
        if self.open_drag_n.size == 1:
            return (
                "grip: it will slip: with one leg nothing holds the robot on the tube while that "
                "leg is open (the bare nodes carry no weight), so every stroke is undone"
            )
        drag = float(self.open_drag_n.min())
        strongest = float(self.body_force_n.max())
        best = int(np.argmax(self.closed_hold_n - (self.open_drag_n.sum() - self.open_drag_n)))
        held = float(self.open_drag_n.sum() - self.open_drag_n[best])
        if self.verdict == "stalls":
            return (
                f"grip: it will stall: the bodies' force ({_mn(strongest)} at most, alpha x "
                f"charge at this drive) is below the drag of the lightest open leg "
                f"({_mn(drag)} = {mu} x its {_mn(drag / self.friction_coefficient)} share of "
                f"the robot's {_mn(self.weight_n)} weight): no leg can be dragged"
            )
        if self.verdict == "slips":
            return (
                f"grip: it will slip: the best closed leg's grip ({_mn(self.closed_hold_n[best])}"
                f" = {mu} x (weight share + grip force {_mn(self.grip_force_n[best])})) is "
                f"below the drag of the open legs it must hold ({_mn(held)}): the gripping "
                "leg is pulled along"
            )
        return (
            f"grip: crawls: leg {best + 1} closed holds {_mn(self.closed_hold_n[best])} against "
            f"the open legs' {_mn(held)}, and the bodies' {_mn(strongest)} is "
            f"{strongest / drag:.3g}x the lightest open leg's drag ({mu}, weight "
            f"{_mn(self.weight_n)}; Coulomb, horizontal tube)"
        )

    def as_dict(self) -> dict[str, object]:
        """JSON-ready (SI)."""
        return {
            "verdict": self.verdict,
            "message": self.message,
            "friction_coefficient": self.friction_coefficient,
            "weight_n": self.weight_n,
            "leg_weight_n": self.leg_weight_n.tolist(),
            "grip_force_n": self.grip_force_n.tolist(),
            "open_drag_n": self.open_drag_n.tolist(),
            "closed_hold_n": self.closed_hold_n.tolist(),
            "body_force_n": self.body_force_n.tolist(),
            "hold_margin_n": self.hold_margin_n,
            "stroke_loss": self.stroke_loss,
        }


def _mn(force_n: float) -> str:
    value = 1e3 * float(force_n)
    return f"{value:.3g} mN" if value >= 0.1 else f"{1e3 * value:.3g} uN"


def grip_check(model: ChainModel, drive: Drive = DEFAULT_DRIVE) -> GripCheck:
    """The Coulomb balance of ``model`` driven by ``drive`` (see the module docstring).

    With ``friction_coefficient = inf`` (the viscous model) the balance has no meaning; the
    chain's default mu is used instead, so the verdict always speaks of a real tube.
    """
    finite = np.isfinite(model.friction_coefficient)
    mu = model.friction_coefficient if finite else FRICTION_COEFFICIENT
    amplitude = drive.amplitudes(model.n_actuators)
    omega = 2 * np.pi * drive.frequency_hz
    tau = model.time_constant_s
    charge = model.capacitance_f * amplitude / np.sqrt(1.0 + (omega * tau) ** 2)
    n_b = model.n_bodies
    assert model.leg_weight_n is not None and model.grip_force_n is not None
    weights = model.leg_weight_n
    grips = model.grip_force_n * amplitude[n_b:] / GRIP_REFERENCE_V
    body_force = model.alpha_n_per_c * charge[:n_b]
    open_drag = mu * weights
    closed_hold = mu * (weights + grips)
    margins = closed_hold - (open_drag.sum() - open_drag)
    lightest = float(open_drag.min()) if open_drag.size else 0.0
    strongest = float(body_force.max())
    verdict: Literal["crawls", "slips", "stalls"] = "crawls"
    if open_drag.size < 2:  # an inchworm needs a leg to hold while another moves
        verdict = "slips"
    elif strongest <= lightest:
        verdict = "stalls"
    elif margins.max() < 0:
        verdict = "slips"
    return GripCheck(
        verdict=verdict,
        friction_coefficient=float(mu),
        weight_n=model.total_mass_kg * GRAVITY_M_S2,
        leg_weight_n=np.asarray(weights, dtype=float),
        grip_force_n=np.asarray(grips, dtype=float),
        open_drag_n=open_drag,
        closed_hold_n=closed_hold,
        body_force_n=np.asarray(body_force, dtype=float),
        hold_margin_n=float(margins.max()) if margins.size else 0.0,
        stroke_loss=lightest / strongest,
    )
