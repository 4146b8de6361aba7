"""A printer file (``recipes/printers/*.toml``): build volume, nozzle, heater limits, flavour."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from ipmcfab.resources import find_recipe
from ipmcfab.specs.base import Provenanced, load_spec

__all__ = ["Printer", "load_printer"]


class Printer(Provenanced):
    """A custom high-temperature FFF printer with a constrained filament path."""

    name: str = Field(min_length=1, description="Short name, as used on the command line.")
    build_x_mm: float = Field(gt=0, le=2000, description="Build volume along X (mm).")
    build_y_mm: float = Field(gt=0, le=2000, description="Build volume along Y (mm).")
    build_z_mm: float = Field(gt=0, le=2000, description="Build volume along Z (mm).")
    nozzle_diameter_mm: float = Field(gt=0.05, le=3, description="Nozzle bore (mm).")
    filament_diameter_mm: float = Field(gt=0.5, le=5, description="Filament diameter (mm).")
    max_nozzle_temp_c: float = Field(gt=0, le=500, description="Hot-end heater limit (deg C).")
    max_bed_temp_c: float = Field(gt=0, le=400, description="Bed heater limit (deg C).")
    flavor: Literal["marlin", "reprapfirmware", "klipper"] = Field(
        default="marlin", description="G-code dialect of the firmware."
    )


def load_printer(name_or_path: str | Path, overrides: tuple[str, ...] = ()) -> Printer:
    """Load a printer by name (``ipmc-printer``) or path, with ``key=value`` overrides."""
    return load_spec(Printer, find_recipe("printers", name_or_path), overrides)
