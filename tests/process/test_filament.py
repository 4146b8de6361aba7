"""Filament settings by mass conservation, and the paper's windows."""

from __future__ import annotations

import math

import pytest

from ipmcfab.errors import ProcessError
from ipmcfab.process.filament import draw_speed_mm_s, plan_filament
from ipmcfab.specs.chemistry import ChemistryRecipe


def test_draw_speed_conserves_mass() -> None:
    v = draw_speed_mm_s(2.0, 15.0, 1.75)
    assert v * 1.75**2 == pytest.approx(15.0 * 2.0**2)


def test_plan_against_hand_numbers(recipe: ChemistryRecipe) -> None:
    plan = plan_filament(recipe.filament, 1.75, 2.0, 700.0, "mesh volume")
    area = math.pi * 1.75**2 / 4
    assert plan.grams_per_m == pytest.approx(area * 1000 * 2.0e-3)  # 4.81 g/m
    assert plan.length_m == pytest.approx(700 * 1.2 / area / 1000)
    assert plan.mass_g == pytest.approx(700 * 1.2 * 2.0e-3)
    assert plan.draw_speed_mm_s == pytest.approx(15 * (2 / 1.75) ** 2)


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [
        ({"extrusion_temp_c": 210.0}, "extrusion temperature"),
        ({"extrusion_temp_c": 310.0}, "extrusion temperature"),
        ({"extrusion_speed_mm_s": 5.0}, "extrusion speed"),
        ({"extrusion_speed_mm_s": 130.0}, "extrusion speed"),
        ({"die_diameter_mm": 6.0, "extrusion_speed_mm_s": 20.0}, "draw speed"),
        ({"die_diameter_mm": 1.0}, "wider than"),
    ],
)
def test_outside_the_windows_is_refused(
    recipe: ChemistryRecipe, kwargs: dict[str, float], reason: str
) -> None:
    with pytest.raises(ProcessError, match=reason):
        plan_filament(recipe.filament, 1.75, 2.0, 100.0, "mesh volume", **kwargs)
