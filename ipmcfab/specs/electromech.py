"""Electromechanical constants of the finished IPMC (``[electromechanical]`` of a material file).

Owned by the estimates; see ``recipes/materials/*.toml`` for values and sources.
"""

from __future__ import annotations

from pydantic import Field

from ipmcfab.specs.base import Provenanced

__all__ = ["ElectromechanicalProperties"]


class ElectromechanicalProperties(Provenanced):
    """Constants that turn a part's geometry into R, C, k, m, b and alpha."""

    hydrated_density_g_cm3: float = Field(
        gt=0, le=5, description="Density of the hydrated, plated IPMC (g/cm^3)."
    )
