"""Electroless platinum: acid exchange, Pt-ammine soak, NaBH4 reduction, repeated.

Amounts come from the part and the bath:

- salt and Pt in each soak: bath volume x concentration x molar mass;
- what the part can take up: its ion-exchange capacity, one Pt(NH3)4 2+ per two sulfonate
  sites, over the whole body (polymer mass / EW / 2 x M_Pt) and over the surface layer the Pt
  reaches in a soak (plated area x ``pt_penetration_um``), the smaller being the estimate;
- the Pt the area rule offers (``area_dose_mg_pt_per_cm2`` x plated area);
- NaBH4: a fixed dose per litre of water at a fixed interval (the BH4- mostly hydrolyses, so
  it scales with the bath, not with the Pt), compared with the stoichiometric need;
- cost: the Pt bought in the salt at a price the user sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ipmcfab.errors import ProcessError
from ipmcfab.process.constants import (
    NABH4_G_PER_MOL,
    PT_G_PER_MOL,
    PT_PER_NABH4,
    PT_SALT_G_PER_MOL,
)
from ipmcfab.specs.chemistry import PlatingRecipe

__all__ = ["Addition", "PlatingPlan", "plan_plating"]


@dataclass(frozen=True)
class Addition:
    """One dose of reducing agent: when (min from the step start), how much, at what temperature."""

    at_min: float
    reagent: str
    solution_ml: float
    active_g: float
    temperature_c: float


@dataclass(frozen=True)
class PlatingPlan:
    """Everything the plating steps need, in the units of the bench.

    bath_ml : volume of each soak, reduction and rinse (mL). cycles : soak + reduction cycles.
    acid, acid_wt_pct : the exchange acid. salt_g_per_l, salt_g_per_cycle, pt_g_per_cycle :
    the soak. plated_area_mm2 : area of all electrode regions. polymer_g : precursor mass.
    capacity_pt_g : whole-body ion-exchange ceiling of Pt per cycle.
    surface_capacity_pt_g : ceiling within the surface layer the Pt reaches.
    expected_uptake_pt_g : min(Pt offered, surface ceiling) per cycle.
    area_dose_pt_g : Pt the area rule offers per cycle. reduction : the NaBH4 additions of one
    cycle. nabh4_g_per_cycle, nabh4_needed_g : supplied and stoichiometric per cycle.
    develop : additions of the optional electroless developing step (empty when not asked).
    develop_salt_g : its fresh salt. pt_price_usd_per_g : price used.
    salt_cost_usd : Pt bought in all soaks. deposited_cost_usd : Pt expected in the part.
    notes : what the user must read (for example the 0.2 M note).
    """

    bath_ml: float
    cycles: int
    acid: str
    acid_wt_pct: float
    salt_g_per_l: float
    salt_g_per_cycle: float
    pt_g_per_cycle: float
    plated_area_mm2: float
    polymer_g: float
    capacity_pt_g: float
    surface_capacity_pt_g: float
    expected_uptake_pt_g: float
    area_dose_pt_g: float
    reduction: tuple[Addition, ...]
    nabh4_g_per_cycle: float
    nabh4_needed_g: float
    develop: tuple[Addition, ...]
    develop_salt_g: float
    pt_price_usd_per_g: float
    salt_cost_usd: float
    deposited_cost_usd: float
    notes: tuple[str, ...]


def _schedule(
    duration_min: float,
    interval_min: float,
    start_c: float,
    end_c: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Addition times (from the step start) and the temperature of the ramp at each."""
    times = np.arange(0.0, duration_min - 1e-9, interval_min)
    temps = start_c + (end_c - start_c) * times / duration_min
    return times, temps


def plan_plating(
    recipe: PlatingRecipe,
    bath_ml: float,
    plated_area_mm2: float,
    polymer_g: float,
    density_g_cm3: float,
    equivalent_weight_g_per_eq: float,
    cycles: int | None = None,
    acid: str | None = None,
    develop: bool = False,
    pt_price_usd_per_g: float | None = None,
) -> PlatingPlan:
    """Amounts and schedules of the plating steps.

    bath_ml : volume of each plating bath (mL), > 0. plated_area_mm2 : area of the electrode
    regions (mm^2), > 0. polymer_g : precursor mass (g). density_g_cm3 : of the polymer.
    cycles : soak + reduction cycles (recipe default when None), 1-10. acid : "nitric" or
    "sulfuric" (recipe default when None). develop : add the electroless developing step.
    pt_price_usd_per_g : price of Pt (recipe default when None), > 0.
    Raises ProcessError for a part without plated area or an impossible setting.
    """
    if not (math.isfinite(bath_ml) and bath_ml > 0):
        raise ProcessError(f"--bath-ml {bath_ml:g}: the bath volume must be a positive number")
    if not plated_area_mm2 > 0:
        raise ProcessError(
            "the part has no plated electrode region: plating needs at least one; give the "
            "mesh's face groups or use a shape spec"
        )
    n_cycles = recipe.cycles if cycles is None else int(cycles)
    if not 1 <= n_cycles <= 10:
        raise ProcessError(f"--cycles {n_cycles}: choose 1 to 10 (the paper uses 2 or 3)")
    chosen_acid = recipe.acid if acid is None else acid
    if chosen_acid not in ("nitric", "sulfuric"):
        raise ProcessError(f"--acid {chosen_acid!r}: choose 'nitric' or 'sulfuric'")
    price = recipe.pt_price_usd_per_g if pt_price_usd_per_g is None else pt_price_usd_per_g
    if not (math.isfinite(price) and price > 0):
        raise ProcessError(f"--pt-price-usd-per-g {price:g}: the price must be positive")

    litres = bath_ml / 1000.0
    salt_g_per_l = recipe.salt_concentration_mol_per_l * PT_SALT_G_PER_MOL
    salt_g = litres * salt_g_per_l
    pt_g = litres * recipe.salt_concentration_mol_per_l * PT_G_PER_MOL
    sites_mol = polymer_g / equivalent_weight_g_per_eq
    capacity = sites_mol / recipe.pt_sites_per_ion * PT_G_PER_MOL
    shell_g = plated_area_mm2 * recipe.pt_penetration_um * 1e-3 * density_g_cm3 * 1e-3
    shell_pt_g = shell_g / equivalent_weight_g_per_eq / recipe.pt_sites_per_ion * PT_G_PER_MOL
    surface_capacity = min(capacity, shell_pt_g)
    uptake = min(pt_g, surface_capacity)
    area_dose = recipe.area_dose_mg_pt_per_cm2 * plated_area_mm2 / 100.0 * 1e-3

    times, temps = _schedule(
        recipe.reduction_min,
        recipe.nabh4_interval_min,
        recipe.reduction_start_temperature_c,
        recipe.reduction_end_temperature_c,
    )
    dose_ml = recipe.nabh4_dose_ml_per_l * litres
    dose_g = dose_ml * recipe.nabh4_solution_density_g_ml * recipe.nabh4_solution_wt_pct / 100
    reduction = tuple(
        Addition(float(t), f"NaBH4 {recipe.nabh4_solution_wt_pct:g} wt%", dose_ml, dose_g, float(c))
        for t, c in zip(times, temps, strict=True)
    )
    needed = uptake / PT_G_PER_MOL / PT_PER_NABH4 * NABH4_G_PER_MOL

    develop_steps: tuple[Addition, ...] = ()
    develop_salt = 0.0
    if develop:
        d_times, d_temps = _schedule(
            recipe.develop_min,
            recipe.develop_interval_min,
            recipe.reduction_start_temperature_c,
            recipe.reduction_end_temperature_c,
        )
        develop_salt = recipe.develop_salt_g_per_l * litres
        doses = (
            ("hydroxylamine hydrochloride 5 wt%", recipe.hydroxylamine_dose_ml_per_l),
            ("hydrazine monohydrate 20 wt%", recipe.hydrazine_dose_ml_per_l),
        )
        develop_steps = tuple(
            Addition(float(t), name, per_l * litres, math.nan, float(c))
            for t, c in zip(d_times, d_temps, strict=True)
            for name, per_l in doses
        )

    notes = []
    if salt_g_per_l > recipe.salt_warning_g_per_l:
        notes.append(
            f"NOTE: the paper's {recipe.salt_concentration_mol_per_l:g} M "
            f"tetraammineplatinum(II) chloride monohydrate is {salt_g_per_l:.0f} g of salt per "
            f"litre ({salt_g:.2f} g in this {bath_ml:.0f} mL soak), about "
            f"{salt_g_per_l / recipe.common_practice_salt_g_per_l:.0f}x the "
            f"~{recipe.common_practice_salt_g_per_l:g} g/L of common IPMC practice. It is kept "
            "as the default because the paper states it; 0.2 wt% or 0.02 M may have been meant. "
            "Check before buying; lower it with "
            "--recipe-set plating.salt_concentration_mol_per_l=..."
        )
    if pt_g < area_dose:
        notes.append(
            f"the soak offers {pt_g * 1e3:.1f} mg Pt, less than the "
            f"{recipe.area_dose_mg_pt_per_cm2:g} mg/cm^2 area rule ({area_dose * 1e3:.1f} mg): "
            "use a larger or stronger soak"
        )
    if n_cycles not in (2, 3):
        notes.append(f"{n_cycles} cycles: the paper repeats the soak and reduction 2 or 3 times")
    if dose_g * len(reduction) < needed:
        notes.append("the NaBH4 additions supply less than the stoichiometric need: add more")
    return PlatingPlan(
        bath_ml=bath_ml,
        cycles=n_cycles,
        acid=chosen_acid,
        acid_wt_pct=recipe.nitric_wt_pct if chosen_acid == "nitric" else recipe.sulfuric_wt_pct,
        salt_g_per_l=salt_g_per_l,
        salt_g_per_cycle=salt_g,
        pt_g_per_cycle=pt_g,
        plated_area_mm2=plated_area_mm2,
        polymer_g=polymer_g,
        capacity_pt_g=capacity,
        surface_capacity_pt_g=surface_capacity,
        expected_uptake_pt_g=uptake,
        area_dose_pt_g=area_dose,
        reduction=reduction,
        nabh4_g_per_cycle=dose_g * len(reduction),
        nabh4_needed_g=needed,
        develop=develop_steps,
        develop_salt_g=develop_salt,
        pt_price_usd_per_g=price,
        salt_cost_usd=pt_g * n_cycles * price,
        deposited_cost_usd=uptake * n_cycles * price,
        notes=tuple(notes),
    )
