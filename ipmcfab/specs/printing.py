"""How a material prints: temperatures, speeds, flow limits (``[printing]`` of a material file).

Owned by the slicer; see ``recipes/materials/*.toml`` for the values and their sources.
"""

from __future__ import annotations

from pydantic import Field

from ipmcfab.specs.base import Provenanced

__all__ = ["PrintProperties"]


class PrintProperties(Provenanced):
    """Print settings of one filament material."""

    nozzle_temp_c: float = Field(gt=0, le=450, description="Nozzle temperature (deg C).")
    bed_temp_c: float = Field(ge=0, le=300, description="Bed temperature (deg C).")
    density_g_cm3: float = Field(gt=0, le=5, description="Density of the printed solid (g/cm^3).")
    max_volumetric_flow_mm3_s: float = Field(
        gt=0, le=50, description="Highest melt flow the hot end sustains (mm^3/s)."
    )
    max_filament_feed_mm_s: float = Field(
        gt=0, le=50, description="Highest filament feed before the soft filament buckles (mm/s)."
    )
    print_speed_mm_s: float = Field(gt=0, le=300, description="Nominal extruding speed (mm/s).")
    first_layer_speed_mm_s: float = Field(gt=0, le=300, description="First-layer speed (mm/s).")
    travel_speed_mm_s: float = Field(gt=0, le=500, description="Non-extruding speed (mm/s).")
    retract_length_mm: float = Field(ge=0, le=10, description="Retraction length (mm); 0 = none.")
    retract_speed_mm_s: float = Field(ge=0, le=100, description="Retraction speed (mm/s).")
    extrusion_multiplier: float = Field(gt=0.5, le=1.5, description="Flow multiplier (-).")
