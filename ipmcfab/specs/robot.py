"""The robot spec: a chain of gripper legs (L) and linear-actuator bodies (B), rear to front."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from ipmcfab.errors import SpecError
from ipmcfab.specs.base import FileName, Spec

__all__ = ["RobotSpec", "validate_chain"]


def validate_chain(chain: str) -> str:
    """Return ``chain`` upper-cased after checking it is a valid L/B chain (rear to front).

    Raises:
        SpecError: unknown letters, no body, or two adjacent legs.
    """
    text = chain.strip().upper()
    bad = sorted(set(text) - {"L", "B"})
    if bad:
        raise SpecError(
            f"chain {chain!r}: unknown module letter(s) {''.join(bad)}: use L (leg) and B (body)"
        )
    if "B" not in text:
        raise SpecError(f"chain {chain!r}: a chain needs at least one B (body)")
    if "LL" in text:
        raise SpecError(
            f"chain {chain!r}: two legs (LL) cannot be adjacent: put a body between them"
        )
    return text


class RobotSpec(Spec):
    """A crawling robot (paper Fig. 3, Fig. 5a): modules along a tube, rear to front."""

    kind: Literal["robot"] = Field(description="Marks the file as a robot spec.")
    name: FileName = Field(description="Name used for output files.")
    chain: str = Field(
        description="Modules from rear to front: L = gripper leg, B = linear-actuator body.",
    )
    body: str = Field(
        default="linear-actuator",
        description="Shape preset name, or path relative to this file, of the body part.",
    )
    leg: str = Field(
        default="gripper",
        description="Shape preset name, or path relative to this file, of the leg part.",
    )
    parameters: Literal["measured", "estimate"] = Field(
        default="measured",
        description="Actuator parameters: the paper's Table 1 ('measured') or from geometry.",
    )
    body_actuators: tuple[str, ...] | None = Field(
        default=None,
        description="Measured parameter set for each body, rear to front (default per chain).",
    )
    leg_actuators: tuple[str, ...] | None = Field(
        default=None,
        description="Measured parameter set for each leg, rear to front (default per chain).",
    )
    module_gap_mm: float = Field(
        default=0.0,
        ge=0,
        le=50,
        description="Axial gap between neighbouring modules in the assembly (mm).",
    )

    @field_validator("chain")
    @classmethod
    def _valid_chain(cls, chain: str) -> str:
        return validate_chain(chain)  # a SpecError is a ValueError: pydantic reports it

    @model_validator(mode="after")
    def _actuator_counts(self) -> RobotSpec:
        n_bodies, n_legs = self.chain.count("B"), self.chain.count("L")
        if self.body_actuators is not None and len(self.body_actuators) != n_bodies:
            raise ValueError(
                f"body_actuators has {len(self.body_actuators)} entries, chain has {n_bodies} B"
            )
        if self.leg_actuators is not None and len(self.leg_actuators) != n_legs:
            raise ValueError(
                f"leg_actuators has {len(self.leg_actuators)} entries, chain has {n_legs} L"
            )
        return self

    @property
    def n_bodies(self) -> int:
        """Number of linear-actuator bodies in the chain."""
        return self.chain.count("B")

    @property
    def n_legs(self) -> int:
        """Number of gripper legs in the chain."""
        return self.chain.count("L")
