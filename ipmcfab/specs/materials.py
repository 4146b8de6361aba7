"""A material file: name, print settings, chemistry and electromechanical constants."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from ipmcfab.resources import find_recipe
from ipmcfab.specs.base import Spec, load_spec
from ipmcfab.specs.electromech import ElectromechanicalProperties
from ipmcfab.specs.material_chemistry import ChemistryProperties
from ipmcfab.specs.printing import PrintProperties

__all__ = ["Material", "load_material"]


class Material(Spec):
    """One material of ``recipes/materials/``."""

    name: str = Field(min_length=1, description="Short name, as used on the command line.")
    description: str = Field(description="What the material is.")
    printing: PrintProperties
    chemistry: ChemistryProperties | None = None
    electromechanical: ElectromechanicalProperties | None = None


def load_material(name_or_path: str | Path, overrides: tuple[str, ...] = ()) -> Material:
    """Load a material by name (``xr-resin``) or path, with ``key=value`` overrides."""
    return load_spec(Material, find_recipe("materials", name_or_path), overrides)
