"""Speed limits of the constrained filament path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ipmcfab.slicer.feeds import SPEED_MARGIN, limited_speed_mm_s
from ipmcfab.specs.materials import load_material


def test_speed_is_capped_by_flow_and_by_feed() -> None:
    printing = load_material("xr-resin", ("printing.max_filament_feed_mm_s=0.2",)).printing
    area = np.array([0.01, 0.08, 0.2])
    v = limited_speed_mm_s(area, 10.0, printing, 1.75)
    fil = math.pi * 1.75**2 / 4
    by_flow = SPEED_MARGIN * 1.5 / area
    by_feed = SPEED_MARGIN * 0.2 * fil / area
    assert np.allclose(v, np.minimum(10.0, np.minimum(by_flow, by_feed)))
    assert np.all(v * area <= 1.5) and np.all(v * area / fil <= 0.2 + 1e-12)
    assert v[0] == pytest.approx(10.0)  # a thin bead runs at the nominal speed
