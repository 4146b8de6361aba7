"""Shared meshes and parts of the process tests (built once per session: they are slow-ish)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely.geometry
import trimesh

from ipmcfab.geometry import ellipse, load_input
from ipmcfab.geometry.part import Part
from ipmcfab.specs.chemistry import ChemistryRecipe, load_chemistry_recipe
from ipmcfab.specs.materials import Material, load_material


def offset_ring(a_mm: float, b_mm: float, wall_mm: float, height_mm: float) -> trimesh.Trimesh:
    """The actuator's ring alone: the outer ellipse and its inward offset, extruded."""
    t = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    outer = ellipse.point(a_mm, b_mm, t)
    inner = ellipse.point(a_mm, b_mm, t, wall_mm)
    return trimesh.creation.extrude_polygon(
        shapely.geometry.Polygon(outer, [inner[::-1]]), height_mm
    )


@pytest.fixture(scope="session")
def recipe() -> ChemistryRecipe:
    return load_chemistry_recipe("carrico2019")


@pytest.fixture(scope="session")
def xr_resin() -> Material:
    return load_material("xr-resin")


@pytest.fixture(scope="session")
def actuator() -> Part:
    part = load_input("linear-actuator")
    assert isinstance(part, Part)
    return part


@pytest.fixture(scope="session")
def gripper_part() -> Part:
    part = load_input("gripper")
    assert isinstance(part, Part)
    return part


@pytest.fixture(scope="session")
def plate_part() -> Part:
    return Part.whole_surface(trimesh.creation.box((20.0, 10.0, 0.6)), "plate")
