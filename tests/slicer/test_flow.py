"""The bead model against its closed forms."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.errors import SliceError
from ipmcfab.slicer.flow import Flow, bead_area_mm2, filament_area_mm2, width_from_area_mm


def test_area_and_spacing_closed_form() -> None:
    flow = Flow(width_mm=0.45, height_mm=0.2)
    # rectangle 0.45 x 0.2 minus the corners the semicircular ends miss: h^2 (1 - pi/4)
    assert flow.area_mm2 == pytest.approx(0.45 * 0.2 - 0.2**2 * (1 - math.pi / 4), rel=1e-12)
    assert flow.spacing_mm == pytest.approx(0.45 - 0.2 * (1 - math.pi / 4), rel=1e-12)


def test_e_per_mm_is_area_over_filament_section() -> None:
    flow = Flow(0.45, 0.1)
    expected = flow.area_mm2 * 1.05 / (math.pi * 1.75**2 / 4)
    assert flow.e_per_mm(1.75, 1.05) == pytest.approx(expected, rel=1e-12)
    assert filament_area_mm2(1.75) == pytest.approx(2.4052818754, rel=1e-9)


@given(st.floats(0.05, 0.6), st.floats(0.2, 2.0))
def test_width_from_area_inverts_area(height: float, width_factor: float) -> None:
    width = height * (1 - math.pi / 4) + width_factor * height
    area = bead_area_mm2(width, height)
    assert float(width_from_area_mm(area, height)) == pytest.approx(width, rel=1e-9)
    assert Flow.from_spacing(Flow(width, height).spacing_mm, height).width_mm == pytest.approx(
        width
    )


def test_with_methods_return_new_values() -> None:
    flow = Flow(0.45, 0.1)
    assert flow.with_width(0.5).width_mm == 0.5 and flow.width_mm == 0.45
    assert flow.with_height(0.2).height_mm == 0.2


@pytest.mark.parametrize(("width", "height"), [(0.45, 0.0), (0.45, -0.1), (0.01, 0.2)])
def test_impossible_beads_raise(width: float, height: float) -> None:
    with pytest.raises(SliceError):
        Flow(width, height)
