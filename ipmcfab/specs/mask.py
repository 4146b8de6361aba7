"""A masking material (``recipes/materials/*-mask.toml``): print settings plus masking data.

Printed as the second tool (T1) along the electrode gaps (:mod:`ipmcfab.slicer.mask`). Its
``[printing]`` table is a material's (:class:`~ipmcfab.specs.printing.PrintProperties`), so the
slicer limits its flow like any material; ``[masking]`` holds the numbers only a mask has, and
``[[candidates]]`` the polymers considered, each property with provenance and confidence.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator, model_validator

from ipmcfab.errors import SpecError
from ipmcfab.resources import find_recipe, list_names, recipes_dir
from ipmcfab.specs.base import FileName, Provenanced, Spec, load_spec, load_toml
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printing import PrintProperties

__all__ = [
    "MaskProperties",
    "MaskClaim",
    "MaskCandidate",
    "MaskMaterial",
    "CANDIDATE_PROPERTIES",
    "load_mask_material",
    "mask_names",
]

#: The properties every candidate states (see ``fep-mask.toml``).
CANDIDATE_PROPERTIES = (
    "bond_to_precursor",
    "koh_dmso",
    "acids",
    "plating_bath",
    "pt_salt_uptake",
    "print_temp_c",
    "standby_temp_c",
    "purge_volume_mm3",
)


class MaskProperties(Provenanced):
    """What only a mask needs: skin margin, standby temperatures, purge volumes, heat rate."""

    skin_margin_um: float = Field(
        ge=0, le=2000, description="Mask skin beyond the Pt penetration depth (um)."
    )
    standby_temp_c: float = Field(
        ge=0, le=450, description="Mask nozzle while the precursor prints (deg C)."
    )
    purge_volume_mm3: float = Field(
        ge=0, le=500, description="Mask melt purged on the tower after each standby (mm^3)."
    )
    host_standby_temp_c: float = Field(
        ge=0, le=450, description="Precursor nozzle (T0) while the mask prints (deg C)."
    )
    host_purge_volume_mm3: float = Field(
        ge=0, le=500, description="Precursor melt purged after each standby (mm^3)."
    )
    heat_rate_c_per_s: float = Field(
        gt=0, le=50, description="Hot-end heating rate, for the reheat waits in the time (C/s)."
    )
    bead_width_ratio: float = Field(
        ge=0.6, le=3, description="Mask bead width over the nozzle diameter (-)."
    )


class MaskClaim(Spec):
    """One property of one candidate: what it is, where that comes from, how sure it is."""

    value: str = Field(min_length=1)
    provenance: str
    confidence: Literal["high", "medium", "low"]

    @field_validator("provenance")
    @classmethod
    def _sourced(cls, text: str) -> str:
        if not text.startswith(("source:", "assumption:")):
            raise ValueError(f"must start with 'source:' or 'assumption:', got {text!r}")
        return text


class MaskCandidate(Spec):
    """A polymer considered for the mask, with every property of :data:`CANDIDATE_PROPERTIES`."""

    name: str = Field(min_length=1)
    verdict: Literal["default", "second choice", "rejected"]
    reason: str = Field(min_length=1)
    bond_to_precursor: MaskClaim
    koh_dmso: MaskClaim
    acids: MaskClaim
    plating_bath: MaskClaim
    pt_salt_uptake: MaskClaim
    print_temp_c: MaskClaim
    standby_temp_c: MaskClaim
    purge_volume_mm3: MaskClaim


class MaskMaterial(Spec):
    """A masking filament: its print settings, masking numbers and the candidates considered."""

    name: FileName = Field(description="Short name, as used on the command line.")
    description: str
    polymer: str = Field(min_length=1, description="The polymer (one of the candidates).")
    printing: PrintProperties
    masking: MaskProperties
    candidates: tuple[MaskCandidate, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _chosen_is_a_candidate(self) -> MaskMaterial:
        chosen = [c for c in self.candidates if c.verdict == "default"]
        if len(chosen) != 1 or chosen[0].name != self.polymer:
            raise ValueError(
                f"candidates must hold exactly one verdict = 'default', named as polymer "
                f"{self.polymer!r}"
            )
        if self.masking.standby_temp_c > self.printing.nozzle_temp_c:
            raise ValueError("masking.standby_temp_c must not exceed printing.nozzle_temp_c")
        return self

    def as_material(self) -> Material:
        """The mask as a plain :class:`Material` (name and print settings), for the slicer."""
        return Material(name=self.name, description=self.description, printing=self.printing)


def mask_names() -> list[str]:
    """Names of the shipped mask materials: the material files with a ``[masking]`` table."""
    folder = recipes_dir() / "materials"
    return [n for n in list_names(folder) if "masking" in load_toml(folder / f"{n}.toml")]


def load_mask_material(name_or_path: str | Path, overrides: tuple[str, ...] = ()) -> MaskMaterial:
    """Load a mask material by name (``fep-mask``) or path; unknown names list the masks."""
    try:
        path = find_recipe("materials", name_or_path)
    except SpecError:
        raise SpecError(
            f"unknown mask material {str(name_or_path)[:60]!r}: known masks are "
            f"{', '.join(mask_names()) or 'none'}",
            field="mask_material",
        ) from None
    if "masking" not in load_toml(path):
        raise SpecError(
            f"{path.stem} is not a mask material (no [masking] table): known masks are "
            f"{', '.join(mask_names()) or 'none'}",
            field="mask_material",
        )
    return load_spec(MaskMaterial, path, overrides)
