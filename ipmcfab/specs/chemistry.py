"""Chemistry of a precursor material (``[chemistry]`` of a material file).

Owned by the process recipes; see ``recipes/materials/*.toml`` for values and sources.
"""

from __future__ import annotations

from pydantic import Field

from ipmcfab.specs.base import Provenanced

__all__ = ["ChemistryProperties"]


class ChemistryProperties(Provenanced):
    """Constants the hydrolysis and plating recipes need from the material."""

    equivalent_weight_g_per_eq: float = Field(
        gt=100, le=5000, description="Equivalent weight of the ionomer (g/eq)."
    )
