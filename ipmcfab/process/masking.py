"""The mask plan of a part: which electrode gaps the mask tool prints, how wide and how deep.

The geometry of the strips and the reasons for the two modes are in :mod:`ipmcfab.slicer.mask`;
this module reads the part's gaps (:func:`~ipmcfab.process.segmentation.segment`), its required
hydrolysis depth (:func:`~ipmcfab.process.depth.penetration_depth`) and the recipe's kinetics to
size them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ipmcfab.errors import SliceError
from ipmcfab.process.depth import penetration_depth
from ipmcfab.process.hydrolysis import hydrolysis_time
from ipmcfab.process.segmentation import Cut, segment
from ipmcfab.slicer.mask import (
    DEFAULT_MASK_MODE,
    MaskedGap,
    MaskMode,
    MaskPlan,
    resolve_mask_mode,
)
from ipmcfab.specs.chemistry import ChemistryRecipe

if TYPE_CHECKING:
    from ipmcfab.geometry.assembly import Assembly
    from ipmcfab.geometry.part import Part
    from ipmcfab.specs.mask import MaskMaterial

__all__ = ["plan_mask", "plan_masks", "front_distance_um"]


def front_distance_um(depth_um: float, recipe: ChemistryRecipe, temperature_c: float) -> float:
    """How far the hydrolysis front has moved (um) when the part leaves the bath.

    The bath lasts until the front reaches ``depth_um`` plus the recipe's dwell; the front keeps
    moving during the dwell (linear model: rate x total time; parabolic: sqrt(k_p x total time)).
    """
    time = hydrolysis_time(depth_um, recipe.hydrolysis, temperature_c)
    if time.model == "linear":
        return float(time.rate_um_per_min * time.total_min)
    k_p = time.rate_um_per_min * recipe.hydrolysis.parabolic_reference_depth_um
    return float(np.sqrt(k_p * time.total_min))


def plan_mask(
    part: Part,
    mask: MaskMaterial,
    recipe: ChemistryRecipe,
    mode: MaskMode = DEFAULT_MASK_MODE,
    *,
    nozzle_diameter_mm: float,
    temperature_c: float | None = None,
) -> MaskPlan:
    """Plan the mask of ``part``: which gaps, how wide, how deep.

    nozzle_diameter_mm : the printer's nozzle (mm); the mask's bead is its
    ``bead_width_ratio`` times that (the skin is at least one bead). temperature_c : bath
    temperature (default the recipe's reference). Raises SliceError for a part with no gap.
    """
    mode = resolve_mask_mode(mode, mask.name)
    bead_mm = mask.masking.bead_width_ratio * nozzle_diameter_mm
    cuts: Sequence[Cut] = segment(part, recipe.segmentation.gap_width_mm).cuts
    if not cuts:
        raise SliceError(
            f"part {part.name!r} has no electrode gap to mask: it has one electrode region "
            "per face",
            field="mask_material",
        )
    temp = recipe.hydrolysis.reference_temperature_c if temperature_c is None else temperature_c
    depth = penetration_depth(part.mesh)
    front_mm = front_distance_um(depth.depth_mm * 1e3, recipe, temp) * 1e-3
    recipe_skin = (recipe.plating.pt_penetration_um + mask.masking.skin_margin_um) * 1e-3
    # Printed at least one mask bead deep: a band thinner than a bead cannot be printed to the
    # 2 % bound, and the deeper mask stays well inside the wall (docs/masking.md).
    skin = max(recipe_skin, bead_mm)
    widening = 0.0 if mode == "through-wall" else 2.0 * front_mm
    gaps = tuple(
        MaskedGap(c.between, c.width_mm, c.width_mm + widening, c.length_mm, c.centreline_mm)
        for c in cuts
    )
    note = (
        f"front {front_mm:.3f} mm after the bath: required depth {depth.depth_mm:.3f} mm "
        f"(the whole part's deepest point) plus the {recipe.hydrolysis.dwell_min:g} min dwell "
        f"at {temp:g} C ({recipe.hydrolysis.model} model)"
    )
    return MaskPlan(mode, skin, recipe_skin, front_mm, widening, gaps, mask, note, bead_mm)


def plan_masks(
    item: Part | Assembly,
    mask_material: str | None,
    recipe: ChemistryRecipe,
    mask_mode: str | None = None,
    nozzle_diameter_mm: float = 0.4,
) -> dict[str, MaskPlan] | None:
    """The mask plan of every distinct part of ``item`` by name, or None without a mask.

    mask_material : a mask's name or file (None: no mask). mask_mode : "through-wall" (the
    default) or "skin". nozzle_diameter_mm : sets the mask's bead (its ``bead_width_ratio``).
    Raises SliceError for a mode without a mask or a part with no gap, SpecError for a name
    that is not a mask material.
    """
    from ipmcfab.process.protocol import parts_of
    from ipmcfab.specs.mask import load_mask_material

    if mask_material is None:
        resolve_mask_mode(mask_mode, None)  # refuses a mode without a mask
        return None
    mode = resolve_mask_mode(mask_mode, mask_material)
    mask = load_mask_material(mask_material)
    return {
        part.name: plan_mask(part, mask, recipe, mode, nozzle_diameter_mm=nozzle_diameter_mm)
        for part, _ in parts_of(item)
    }
