"""Filament from XR-resin pellets: draw speed, mass per metre, length a part needs.

Mass conservation through the die (same density in the melt and the drawn filament, no die
swell): ``v_draw = v_extrusion * (D_die / d)^2``. The paper's windows (Methods, "Filament
extrusion"): 220-300 C, extrusion and drawing rates 10-125 mm/s; a setting outside them is
refused with the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ipmcfab.errors import ProcessError
from ipmcfab.specs.chemistry import FilamentRecipe

__all__ = ["FilamentPlan", "plan_filament", "draw_speed_mm_s"]


@dataclass(frozen=True)
class FilamentPlan:
    """Extruder settings and the filament a part needs.

    extrusion_temp_c : melt temperature. die_diameter_mm, extrusion_speed_mm_s : the die.
    diameter_mm : target filament. draw_speed_mm_s : puller speed for it.
    grams_per_m : filament mass per metre. part_mm3 : material the print deposits.
    volume_source : "G-code" or "mesh volume". waste_margin_pct : extra made.
    length_m, mass_g : filament to make, with the margin.
    """

    extrusion_temp_c: float
    die_diameter_mm: float
    extrusion_speed_mm_s: float
    diameter_mm: float
    draw_speed_mm_s: float
    grams_per_m: float
    part_mm3: float
    volume_source: str
    waste_margin_pct: float
    length_m: float
    mass_g: float


def draw_speed_mm_s(
    die_diameter_mm: float, extrusion_speed_mm_s: float, diameter_mm: float
) -> float:
    """Puller speed (mm/s) that draws the die's melt down to ``diameter_mm``."""
    return extrusion_speed_mm_s * (die_diameter_mm / diameter_mm) ** 2


def _in_window(name: str, value: float, low: float, high: float, why: str) -> None:
    if not (math.isfinite(value) and low <= value <= high):
        raise ProcessError(
            f"{name} {value:.4g} is outside the paper's {low:g}-{high:g} window: {why}"
        )


def plan_filament(
    recipe: FilamentRecipe,
    diameter_mm: float,
    density_g_cm3: float,
    part_mm3: float,
    volume_source: str,
    extrusion_temp_c: float | None = None,
    die_diameter_mm: float | None = None,
    extrusion_speed_mm_s: float | None = None,
) -> FilamentPlan:
    """Settings to draw ``diameter_mm`` filament and the length a part needs.

    diameter_mm : target filament (the printer's). density_g_cm3 : of the precursor.
    part_mm3 : volume the print deposits (from G-code) or the part's mesh volume.
    volume_source : "G-code" or "mesh volume". The margin is added in both cases.
    Others default to the recipe. Raises ProcessError outside the paper's windows.
    """
    temp = recipe.extrusion_temp_c if extrusion_temp_c is None else extrusion_temp_c
    die = recipe.die_diameter_mm if die_diameter_mm is None else die_diameter_mm
    speed = recipe.extrusion_speed_mm_s if extrusion_speed_mm_s is None else extrusion_speed_mm_s
    _in_window(
        "extrusion temperature (C)",
        temp,
        recipe.min_extrusion_temp_c,
        recipe.max_extrusion_temp_c,
        "below it the precursor does not flow, above it the paper has no experience",
    )
    if not (diameter_mm > 0 and die > 0):
        raise ProcessError("filament and die diameters must be positive")
    if diameter_mm > die:
        raise ProcessError(
            f"filament {diameter_mm:g} mm is wider than the {die:g} mm die: drawing only thins"
        )
    _in_window(
        "extrusion speed (mm/s)",
        speed,
        recipe.min_rate_mm_s,
        recipe.max_rate_mm_s,
        "choose a melt speed inside the paper's range",
    )
    draw = draw_speed_mm_s(die, speed, diameter_mm)
    _in_window(
        "draw speed (mm/s)",
        draw,
        recipe.min_rate_mm_s,
        recipe.max_rate_mm_s,
        f"the die ({die:g} mm) and melt speed ({speed:g} mm/s) need this puller speed for "
        f"{diameter_mm:g} mm filament; change the die or the melt speed",
    )
    if not (math.isfinite(part_mm3) and part_mm3 > 0):
        raise ProcessError(f"part volume {part_mm3:g} mm^3 must be positive")
    area = math.pi * diameter_mm**2 / 4.0
    grams_per_m = area * 1000.0 * density_g_cm3 * 1e-3
    volume = part_mm3 * (1 + recipe.waste_margin_pct / 100.0)
    return FilamentPlan(
        extrusion_temp_c=temp,
        die_diameter_mm=die,
        extrusion_speed_mm_s=speed,
        diameter_mm=diameter_mm,
        draw_speed_mm_s=draw,
        grams_per_m=grams_per_m,
        part_mm3=part_mm3,
        volume_source=volume_source,
        waste_margin_pct=recipe.waste_margin_pct,
        length_m=volume / area / 1000.0,
        mass_g=volume * density_g_cm3 * 1e-3,
    )
