"""Electromechanical constants of the finished IPMC (``[electromechanical]`` of a material file).

Owned by the estimates (``ipmcfab.estimate``); see ``recipes/materials/*.toml`` for values and
sources. Units here are the ones researchers quote (mF/cm^2, ohm/sq, MPa); the estimates
convert them to SI once, in ``ipmcfab.estimate.constants``.
"""

from __future__ import annotations

from pydantic import Field

from ipmcfab.specs.base import Provenanced

__all__ = ["ElectromechanicalProperties"]


class ElectromechanicalProperties(Provenanced):
    """Constants that turn a part's geometry into R, C, k, m, b, c and alpha."""

    hydrated_density_g_cm3: float = Field(
        gt=0, le=5, description="Density of the hydrated, plated IPMC (g/cm^3)."
    )
    hydration_linear_swelling: float = Field(
        ge=0,
        le=0.5,
        description="Linear swelling from the printed to the hydrated part (fraction, isotropic).",
    )
    electrode_areal_mass_mg_cm2: float = Field(
        ge=0, le=50, description="Platinum loading per plated area (mg/cm^2)."
    )
    youngs_modulus_mpa: float = Field(
        gt=0, le=5000, description="Young's modulus of the hydrated IPMC (MPa)."
    )
    poisson_ratio: float = Field(
        ge=0, le=0.5, description="Poisson's ratio of the hydrated IPMC (-)."
    )
    specific_capacitance_mf_cm2: float = Field(
        gt=0,
        le=1000,
        description="Low-frequency capacitance per electrode overlap area (mF/cm^2).",
    )
    ionic_conductivity_s_per_m: float = Field(
        gt=0, le=100, description="Through-thickness ionic conductivity (S/m)."
    )
    electrode_sheet_resistance_ohm_sq: float = Field(
        gt=0, le=1e5, description="Sheet resistance of a plated electrode (ohm/sq)."
    )
    contact_resistance_ohm: float = Field(
        ge=0, le=1e4, description="Lead and clamp resistance in series (ohm)."
    )
    coupling_j_per_c: float = Field(
        gt=0,
        le=100,
        description="alpha0: bending stress per charge density (J/C), Chen-Tan coupling.",
    )
    damping_ratio: float = Field(
        gt=0, le=2, description="Modal damping ratio of a body's first mode (-)."
    )
    leg_film_viscosity_mpa_s: float = Field(
        gt=0, le=1e6, description="Viscosity of the film between leg and tube (mPa s)."
    )
    leg_film_thickness_um: float = Field(
        gt=0,
        le=1e4,
        description="Thickness of the sheared film between a gripping leg and the tube (um).",
    )
