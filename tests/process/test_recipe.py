"""The chemistry recipe and the materials' [chemistry]: every number has provenance."""

from __future__ import annotations

import pytest

from ipmcfab.errors import SpecError
from ipmcfab.specs.chemistry import ChemistryRecipe, load_chemistry_recipe
from ipmcfab.specs.materials import load_material


def test_recipe_numbers_are_the_papers(recipe: ChemistryRecipe) -> None:
    hy, pl = recipe.hydrolysis, recipe.plating
    assert (hy.koh_wt_pct, hy.dmso_wt_pct, hy.water_wt_pct) == (15, 35, 50)
    assert (hy.rate_um_per_min, hy.reference_temperature_c, hy.dwell_min) == (1.3, 75, 240)
    assert hy.provenance["rate_um_per_min"].startswith("source: paper")
    assert hy.provenance["activation_energy_kj_per_mol"].startswith("assumption:")
    assert hy.provenance["rate_convention"].startswith("assumption:")
    assert (pl.salt_concentration_mol_per_l, pl.reduction_min, pl.cycles) == (0.2, 180, 3)
    assert pl.soak_range_min == (120, 240) and pl.nitric_wt_pct == 20


@pytest.mark.parametrize("name", ["xr-resin", "aquivion-precursor"])
def test_materials_carry_chemistry(name: str) -> None:
    chem = load_material(name).chemistry
    assert chem is not None and set(chem.provenance) == {
        "equivalent_weight_g_per_eq",
        "precursor_group",
    }


def test_xr_resin_is_nafion_ew_1100() -> None:
    chem = load_material("xr-resin").chemistry
    assert chem is not None and chem.equivalent_weight_g_per_eq == 1100


def test_composition_must_sum_to_100() -> None:
    with pytest.raises(SpecError, match="must be 100"):
        load_chemistry_recipe("carrico2019", ("hydrolysis.koh_wt_pct=20",))


def test_unknown_recipe_is_one_line() -> None:
    with pytest.raises(SpecError, match="unknown chemistry 'nope'"):
        load_chemistry_recipe("nope")
