"""Chemistry: the ``[chemistry]`` of a material file and the recipes of ``recipes/chemistry/``.

Owned by the process recipes. Every number is a :class:`Provenanced` field: the file says
where it comes from (``source: ...``) or why it was chosen (``assumption: ...``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from ipmcfab.resources import find_recipe
from ipmcfab.specs.base import Provenanced, Spec, apply_overrides, load_toml, parse_spec
from ipmcfab.specs.material_chemistry import ChemistryProperties  # re-exported

__all__ = [
    "ChemistryProperties",
    "HydrolysisRecipe",
    "PlatingRecipe",
    "SegmentationRecipe",
    "FilamentRecipe",
    "ProtocolRecipe",
    "ChemistryRecipe",
    "load_chemistry_recipe",
    "USER_PROVENANCE",
]


class HydrolysisRecipe(Provenanced):
    """Base hydrolysis (functionalization) of the -SO2F precursor into the K+ ionomer."""

    koh_wt_pct: float = Field(gt=0, lt=60, description="KOH in the bath (wt%).")
    dmso_wt_pct: float = Field(ge=0, lt=90, description="DMSO in the bath (wt%).")
    water_wt_pct: float = Field(gt=0, lt=100, description="Water in the bath (wt%).")
    koh_pellet_assay_pct: float = Field(
        gt=50, le=100, description="KOH content of the pellets (wt%); the rest is water."
    )
    bath_density_g_ml: float = Field(gt=0.8, lt=2.0, description="Density of the bath (g/mL).")
    reference_temperature_c: float = Field(
        gt=0, lt=100, description="Temperature at which the rate is known (deg C)."
    )
    rate_um_per_min: float = Field(
        gt=0, le=100, description="Penetration rate at the reference temperature (um/min)."
    )
    rate_convention: Literal["per_face"] = Field(
        description="per_face: depth grows at the rate from every wetted surface at once."
    )
    dwell_min: float = Field(ge=0, le=2000, description="Extra time after completion (min).")
    activation_energy_kj_per_mol: float = Field(
        gt=0, le=200, description="Arrhenius activation energy of the rate (kJ/mol)."
    )
    activation_energy_band_kj_per_mol: tuple[float, float] = Field(
        description="Range of activation energies the time is also given for (kJ/mol)."
    )
    depth_basis: Literal["whole", "active"] = Field(
        description="whole: every point of the part converts; active: the electroded walls."
    )
    model: Literal["linear", "parabolic"] = Field(
        description="linear: depth = rate * t; parabolic: depth^2 = k_p * t."
    )
    parabolic_reference_depth_um: float = Field(
        gt=0, le=10000, description="Depth at which the parabolic model equals the linear one (um)."
    )
    min_temperature_c: float = Field(ge=0, le=100, description="Lowest bath temperature (deg C).")
    max_temperature_c: float = Field(ge=0, le=100, description="Highest bath temperature (deg C).")
    bath_margin_mm: float = Field(
        ge=0, le=200, description="Liquid around the part's bounding box on every side (mm)."
    )
    min_bath_ml_per_g: float = Field(
        ge=0, le=1000, description="Least bath volume per gram of polymer (mL/g)."
    )
    koh_per_equivalent_mol: float = Field(
        gt=0, le=10, description="KOH consumed per equivalent of -SO2F (mol/eq)."
    )
    min_koh_excess_ratio: float = Field(
        gt=1, le=1e6, description="Warn when the bath holds less than this times the KOH used."
    )
    rinse_count: int = Field(ge=1, le=10, description="Deionized-water rinses after hydrolysis.")
    rinse_min: float = Field(gt=0, le=600, description="Duration of each rinse (min).")
    rinse_temperature_c: float = Field(gt=0, lt=100, description="Rinse temperature (deg C).")
    stain_methylene_blue_g_per_l: float = Field(
        gt=0, le=50, description="Methylene-blue staining solution (g/L)."
    )
    stain_min: float = Field(gt=0, le=600, description="Staining time of the check coupon (min).")
    stain_ml: float = Field(gt=0, le=10000, description="Staining solution for the coupon (mL).")
    setup_hands_on_min: float = Field(
        ge=0, le=600, description="Hands-on time to weigh, mix and heat the bath (min)."
    )
    coupon_steps_mm: tuple[float, ...] = Field(
        min_length=1, max_length=8, description="Thicknesses of the witness coupon's steps (mm)."
    )
    coupon_width_mm: float = Field(gt=0, le=100, description="Width of the coupon (mm).")
    coupon_step_length_mm: float = Field(gt=0, le=100, description="Length of each step (mm).")
    coupon_pull_fractions: tuple[float, float] = Field(
        description="When the two coupons leave the bath, as fractions of the reaction time."
    )

    @model_validator(mode="after")
    def _composition_and_window(self) -> HydrolysisRecipe:
        total = self.koh_wt_pct + self.dmso_wt_pct + self.water_wt_pct
        if abs(total - 100.0) > 1e-6:
            raise ValueError(f"koh_wt_pct + dmso_wt_pct + water_wt_pct must be 100, got {total:g}")
        if not self.min_temperature_c < self.max_temperature_c:
            raise ValueError("min_temperature_c must be below max_temperature_c")
        low, high = self.activation_energy_band_kj_per_mol
        if not 0 < low <= high <= 200:
            raise ValueError("activation_energy_band_kj_per_mol must be 0 < low <= high <= 200")
        if not 0 < self.coupon_pull_fractions[0] < self.coupon_pull_fractions[1] <= 1:
            raise ValueError("coupon_pull_fractions must be 0 < first < second <= 1")
        if any(not 0 < t <= 50 for t in self.coupon_steps_mm):
            raise ValueError("coupon_steps_mm must lie in (0, 50] mm")
        return self


class PlatingRecipe(Provenanced):
    """Acid exchange, Pt-ammine soak and NaBH4 reduction, repeated (electroless Pt)."""

    acid: Literal["nitric", "sulfuric"] = Field(description="Acid for the K+ -> H+ exchange.")
    nitric_wt_pct: float = Field(gt=0, le=70, description="Nitric acid strength (wt%).")
    sulfuric_wt_pct: float = Field(gt=0, le=98, description="Sulfuric acid strength (wt%).")
    acid_min: float = Field(gt=0, le=1440, description="Acid exchange time (min).")
    acid_temperature_c: float = Field(gt=0, lt=100, description="Acid bath temperature (deg C).")
    rinse_min: float = Field(gt=0, le=600, description="Deionized-water rinse (min).")
    rinse_temperature_c: float = Field(gt=0, lt=100, description="Rinse temperature (deg C).")
    salt_basis: Literal["concentration", "area"] = Field(
        description="concentration: salt_concentration_mol_per_l; area: the area rule's Pt."
    )
    salt_concentration_mol_per_l: float = Field(
        gt=0, le=1, description="[Pt(NH3)4]Cl2.H2O in the soak (mol/L)."
    )
    salt_price_usd_per_g: float = Field(
        gt=0, le=10000, description="Catalogue price of the Pt salt (USD per g of salt)."
    )
    nh4oh_wt_pct: float = Field(gt=0, le=30, description="Ammonia solution for the soak (wt%).")
    nh4oh_ml_per_l: float = Field(
        ge=0, le=100, description="Ammonia solution per litre of soak, to neutralise (mL/L)."
    )
    soak_ph_range: tuple[float, float] = Field(description="pH the soak should read.")
    hcl_wash_normality: float = Field(
        gt=0, le=2, description="Dilute HCl wash after each reduction (mol/L)."
    )
    hcl_wash_min: float = Field(gt=0, le=600, description="Duration of the HCl wash (min).")
    common_practice_salt_g_per_l: float = Field(
        gt=0, le=100, description="Salt concentration of common IPMC practice (g/L)."
    )
    salt_warning_g_per_l: float = Field(
        gt=0, le=500, description="Print a note above this salt concentration (g/L)."
    )
    soak_min: float = Field(gt=0, le=2880, description="Pt-salt soak time (min).")
    soak_range_min: tuple[float, float] = Field(description="Soak window of the source (min).")
    soak_temperature_c: float = Field(gt=0, lt=100, description="Soak temperature (deg C).")
    reduction_min: float = Field(gt=0, le=1440, description="NaBH4 reduction time (min).")
    nabh4_solution_wt_pct: float = Field(gt=0, le=30, description="NaBH4 dosing solution (wt%).")
    nabh4_interval_min: float = Field(gt=0, le=600, description="Time between additions (min).")
    nabh4_dose_ml_per_l: float = Field(
        gt=0, le=200, description="Dosing solution per addition per litre of water (mL/L)."
    )
    nabh4_solution_density_g_ml: float = Field(
        gt=0.9, lt=1.5, description="Density of the dosing solution (g/mL)."
    )
    reduction_start_temperature_c: float = Field(gt=0, lt=100, description="Start (deg C).")
    reduction_end_temperature_c: float = Field(gt=0, lt=100, description="End (deg C).")
    nabh4_completion_ml_per_l: float = Field(
        ge=0, le=500, description="Completion dose after the last addition (mL/L); 0: none."
    )
    nabh4_completion_min: float = Field(
        ge=0, le=600, description="Stirring after the completion dose, at the end temperature."
    )
    counter_ion: Literal["Li", "Na", "K"] = Field(description="Final mobile cation.")
    exchange_normality: float = Field(
        gt=0, le=5, description="Chloride solution of the final cation exchange (mol/L)."
    )
    exchange_min: float = Field(gt=0, le=2880, description="Shortest cation exchange (min).")
    exchange_diffusivity_m2_s: float = Field(
        gt=0, le=1e-6, description="Cation interdiffusion in the ionomer, for exchange times."
    )
    develop: bool = Field(description="Add the electroless developing step by default.")
    cycles: int = Field(ge=1, le=10, description="Soak + reduction cycles.")
    pt_sites_per_ion: int = Field(ge=1, le=4, description="Sulfonate sites per Pt(NH3)4 2+.")
    pt_penetration_um: float = Field(
        gt=0, le=1000, description="Depth of the Pt-loaded surface layer (um)."
    )
    area_dose_mg_pt_per_cm2: float = Field(
        gt=0, le=100, description="Pt offered per cm^2 of plated area per cycle (mg/cm^2)."
    )
    pt_price_usd_per_g: float = Field(gt=0, le=1000, description="Price of platinum (USD/g).")
    develop_min: float = Field(gt=0, le=1440, description="Electroless developing time (min).")
    develop_interval_min: float = Field(gt=0, le=600, description="Between additions (min).")
    hydroxylamine_dose_ml_per_l: float = Field(
        gt=0, le=500, description="5 wt% NH2OH.HCl per addition per litre (mL/L)."
    )
    hydrazine_dose_ml_per_l: float = Field(
        gt=0, le=500, description="20 wt% hydrazine per addition per litre (mL/L)."
    )
    develop_salt_g_per_l: float = Field(
        gt=0, le=100, description="Fresh Pt salt of the developing bath (g/L)."
    )

    @model_validator(mode="after")
    def _windows(self) -> PlatingRecipe:
        low, high = self.soak_range_min
        if not 0 < low <= self.soak_min <= high:
            raise ValueError("soak_min must lie within soak_range_min")
        if self.nabh4_interval_min > self.reduction_min:
            raise ValueError("nabh4_interval_min must not exceed reduction_min")
        if not 0 <= self.soak_ph_range[0] <= self.soak_ph_range[1] <= 14:
            raise ValueError("soak_ph_range must be 0 <= low <= high <= 14")
        return self


class SegmentationRecipe(Provenanced):
    """How electrode regions are separated after plating."""

    gap_width_mm: float = Field(gt=0, le=10, description="Width of a cut between regions (mm).")
    method: Literal["scribe", "laser", "mask"] = Field(description="How the gap is made.")
    min_isolation_kohm: float = Field(
        gt=0, le=1e6, description="Least resistance between separated regions (kOhm)."
    )


class FilamentRecipe(Provenanced):
    """Making filament from pellets: the paper's windows and the chosen settings."""

    min_extrusion_temp_c: float = Field(gt=0, le=500, description="Window, low end (deg C).")
    max_extrusion_temp_c: float = Field(gt=0, le=500, description="Window, high end (deg C).")
    min_rate_mm_s: float = Field(gt=0, le=1000, description="Extrusion/draw rate, low (mm/s).")
    max_rate_mm_s: float = Field(gt=0, le=1000, description="Extrusion/draw rate, high (mm/s).")
    extrusion_temp_c: float = Field(gt=0, le=500, description="Chosen melt temperature (deg C).")
    die_diameter_mm: float = Field(gt=0, le=20, description="Extruder die bore (mm).")
    extrusion_speed_mm_s: float = Field(gt=0, le=1000, description="Melt speed in the die (mm/s).")
    waste_margin_pct: float = Field(ge=0, le=500, description="Extra filament to make (%).")

    @model_validator(mode="after")
    def _ordered(self) -> FilamentRecipe:
        if not self.min_extrusion_temp_c < self.max_extrusion_temp_c:
            raise ValueError("min_extrusion_temp_c must be below max_extrusion_temp_c")
        if not self.min_rate_mm_s < self.max_rate_mm_s:
            raise ValueError("min_rate_mm_s must be below max_rate_mm_s")
        return self


class ProtocolRecipe(Provenanced):
    """Hands-on time of the bench work (for the protocol's timeline)."""

    transfer_hands_on_min: float = Field(
        ge=0, le=120, description="Moving the part between baths (min)."
    )
    mix_hands_on_min: float = Field(ge=0, le=240, description="Making up a plating bath (min).")
    addition_hands_on_min: float = Field(
        ge=0, le=60, description="One addition of reducing agent (min)."
    )
    check_hands_on_min: float = Field(ge=0, le=240, description="A check between steps (min).")
    scribe_speed_mm_per_min: float = Field(
        gt=0, le=1000, description="Careful scribing speed along a cut (mm/min)."
    )
    mask_mm2_per_min: float = Field(
        gt=0, le=10000, description="Abrading or masking unplated faces (mm^2/min)."
    )


class ChemistryRecipe(Spec):
    """One file of ``recipes/chemistry/``: every stage of the wet work after printing."""

    name: str = Field(min_length=1, description="Short name, as used on the command line.")
    description: str = Field(description="What the recipe follows.")
    hydrolysis: HydrolysisRecipe
    plating: PlatingRecipe
    segmentation: SegmentationRecipe
    filament: FilamentRecipe
    protocol: ProtocolRecipe


#: Provenance of a value the user set over the recipe's (a witness-coupon rate, a quote).
USER_PROVENANCE = "source: set by the user over the recipe (for example a measured value)"


def load_chemistry_recipe(
    name_or_path: str | Path = "carrico2019", overrides: tuple[str, ...] = ()
) -> ChemistryRecipe:
    """Load a chemistry recipe by name (``carrico2019``) or path, with ``key=value`` overrides.

    An overridden field's provenance becomes :data:`USER_PROVENANCE`, so the protocol does not
    cite the recipe's source for the user's number. Raises SpecError (one line) for an unknown
    name, a malformed file or an invalid field.
    """
    path = find_recipe("chemistry", name_or_path)
    data = apply_overrides(load_toml(path), overrides)
    for item in overrides:
        key = item.partition("=")[0].strip().split(".")
        section = data.get(key[0]) if len(key) == 2 else None
        if isinstance(section, dict) and isinstance(section.get("provenance"), dict):
            if key[1] != "provenance" and key[1] in section["provenance"]:
                section["provenance"][key[1]] = USER_PROVENANCE
    return parse_spec(ChemistryRecipe, data, path)
