"""The ``[chemistry]`` table of a material file: what the process recipes need from it.

Apart from :mod:`ipmcfab.specs.chemistry` (the recipes of ``recipes/chemistry/``, which
re-exports it) so that loading a material, as every ``ipmcfab slice`` does, builds this one
model and not the recipes' (measured: 5 ms of the command's start-up).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ipmcfab.specs.base import Provenanced

__all__ = ["ChemistryProperties"]


class ChemistryProperties(Provenanced):
    """Constants the hydrolysis and plating recipes need from the material."""

    equivalent_weight_g_per_eq: float = Field(
        gt=100, le=5000, description="Equivalent weight of the ionomer (g/eq)."
    )
    precursor_group: Literal["SO2F"] = Field(
        default="SO2F", description="Functional group of the printed precursor."
    )
