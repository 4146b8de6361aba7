"""Robot chain validation."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from ipmcfab.specs.robot import RobotSpec


@pytest.mark.parametrize("chain", ["LBBL", "LBLBL", "BLB", "B", "lbbl"])
def test_valid_chains(chain: str) -> None:
    spec = RobotSpec(kind="robot", name="r", chain=chain)
    assert spec.chain == chain.upper()


@pytest.mark.parametrize(
    ("chain", "fragment"), [("LLB", "adjacent"), ("LXL", "unknown"), ("L", "at least one B")]
)
def test_invalid_chains(chain: str, fragment: str) -> None:
    with pytest.raises(ValidationError, match=fragment):
        RobotSpec(kind="robot", name="r", chain=chain)


def test_actuator_count_must_match_chain() -> None:
    with pytest.raises(ValidationError, match="body_actuators"):
        RobotSpec(kind="robot", name="r", chain="LBBL", body_actuators=("one",))
