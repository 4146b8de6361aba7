"""Platinum amounts: hand calculations and scaling with area and bath volume."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.errors import ProcessError
from ipmcfab.process.constants import PT_G_PER_MOL, PT_SALT_G_PER_MOL
from ipmcfab.process.plating import plan_plating
from ipmcfab.specs.chemistry import ChemistryRecipe

EW, RHO = 1100.0, 2.0


def _plan(recipe: ChemistryRecipe, bath: float = 100.0, area: float = 500.0, grams: float = 1.0):
    return plan_plating(recipe.plating, bath, area, grams, RHO, EW)


def test_salt_and_platinum_of_a_soak(recipe: ChemistryRecipe) -> None:
    plan = _plan(recipe, bath=100.0)
    assert plan.salt_g_per_cycle == pytest.approx(0.1 * 0.2 * PT_SALT_G_PER_MOL)  # 7.04 g
    assert plan.pt_g_per_cycle == pytest.approx(0.1 * 0.2 * PT_G_PER_MOL)
    assert plan.salt_g_per_l == pytest.approx(70.42, abs=0.01)
    assert any("70 g of salt per litre" in n and "~1 g/L" in n for n in plan.notes)


def test_no_note_at_common_practice(recipe: ChemistryRecipe) -> None:
    weak = recipe.plating.model_copy(update={"salt_concentration_mol_per_l": 0.003})
    plan = plan_plating(weak, 100.0, 50.0, 1.0, RHO, EW)
    assert not any("salt per litre" in n for n in plan.notes)


def test_uptake_ceiling_from_ion_exchange_capacity(recipe: ChemistryRecipe) -> None:
    plan = _plan(recipe, grams=1.0, area=500.0)
    # 1 g / 1100 g/eq = 0.909 mmol sites; 2 per Pt -> 88.7 mg Pt (ipmc-notes 2.4).
    assert plan.capacity_pt_g * 1e3 == pytest.approx(88.7, abs=0.05)
    shell_g = 500.0 * recipe.plating.pt_penetration_um * 1e-3 * RHO * 1e-3
    assert plan.surface_capacity_pt_g == pytest.approx(shell_g / EW / 2 * PT_G_PER_MOL)
    assert plan.expected_uptake_pt_g == pytest.approx(
        min(plan.pt_g_per_cycle, shell_g / EW / 2 * PT_G_PER_MOL)
    )


def test_reduction_schedule_every_half_hour_over_three_hours(recipe: ChemistryRecipe) -> None:
    plan = _plan(recipe, bath=180.0)
    assert [a.at_min for a in plan.reduction] == [0, 30, 60, 90, 120, 150]
    assert plan.reduction[0].temperature_c == 40 and plan.reduction[-1].temperature_c < 60
    # Kim & Shahinpoor: 2 mL of 5 wt% per 180 mL of water per addition.
    assert plan.reduction[0].solution_ml == pytest.approx(2.0, abs=0.01)
    assert plan.nabh4_g_per_cycle > plan.nabh4_needed_g


@given(
    bath=st.floats(5.0, 5000.0),
    area=st.floats(1.0, 1e4),
    factor=st.floats(0.1, 10.0),
)
def test_amounts_scale_with_bath_and_area(
    recipe: ChemistryRecipe, bath: float, area: float, factor: float
) -> None:
    base = plan_plating(recipe.plating, bath, area, 1e3, RHO, EW)
    more_bath = plan_plating(recipe.plating, bath * factor, area, 1e3, RHO, EW)
    more_area = plan_plating(recipe.plating, bath, area * factor, 1e3, RHO, EW)
    # Salt, Pt offered and NaBH4 follow the bath volume and ignore the area ...
    assert more_bath.salt_g_per_cycle == pytest.approx(base.salt_g_per_cycle * factor)
    assert more_bath.pt_g_per_cycle == pytest.approx(base.pt_g_per_cycle * factor)
    assert more_bath.nabh4_g_per_cycle == pytest.approx(base.nabh4_g_per_cycle * factor)
    assert more_area.salt_g_per_cycle == pytest.approx(base.salt_g_per_cycle)
    # ... the area rule and the surface-layer ceiling follow the plated area.
    assert more_area.area_dose_pt_g == pytest.approx(base.area_dose_pt_g * factor)
    assert more_area.surface_capacity_pt_g == pytest.approx(base.surface_capacity_pt_g * factor)
    assert more_bath.surface_capacity_pt_g == pytest.approx(base.surface_capacity_pt_g)
    # The whole-body ceiling follows the polymer mass only.
    assert more_area.capacity_pt_g == pytest.approx(base.capacity_pt_g)


@given(cycles=st.integers(1, 10), price=st.floats(1.0, 200.0))
def test_cost_is_pt_bought_times_price(recipe: ChemistryRecipe, cycles: int, price: float) -> None:
    plan = plan_plating(recipe.plating, 50.0, 100.0, 0.5, RHO, EW, cycles, None, False, price)
    assert plan.salt_cost_usd == pytest.approx(plan.pt_g_per_cycle * cycles * price)


def test_bad_plating_inputs(recipe: ChemistryRecipe) -> None:
    with pytest.raises(ProcessError, match="no plated electrode region"):
        plan_plating(recipe.plating, 50.0, 0.0, 0.5, RHO, EW)
    with pytest.raises(ProcessError, match="--cycles 0"):
        plan_plating(recipe.plating, 50.0, 10.0, 0.5, RHO, EW, cycles=0)
    with pytest.raises(ProcessError, match="--acid"):
        plan_plating(recipe.plating, 50.0, 10.0, 0.5, RHO, EW, acid="hydrochloric")
    with pytest.raises(ProcessError, match="--bath-ml"):
        plan_plating(recipe.plating, -1.0, 10.0, 0.5, RHO, EW)


def test_develop_adds_timed_additions(recipe: ChemistryRecipe) -> None:
    plan = plan_plating(recipe.plating, 240.0, 100.0, 0.5, RHO, EW, develop=True)
    hydroxylamine = [a for a in plan.develop if "hydroxylamine" in a.reagent]
    assert len(hydroxylamine) == 8 and hydroxylamine[0].solution_ml == pytest.approx(6.0)
    assert plan.develop_salt_g == pytest.approx(0.4 * 0.24)
