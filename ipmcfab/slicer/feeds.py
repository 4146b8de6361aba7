"""The constrained filament path: how fast each bead may be laid.

A bead of cross-section ``A`` (mm^2) laid at ``v`` (mm/s) melts ``Q = v * A * multiplier``
mm^3/s and pulls filament at ``Q / filament_area`` mm/s. Both are capped by the material
(``max_volumetric_flow_mm3_s``, ``max_filament_feed_mm_s``); a bead is slowed until both hold,
with a small margin so that the rounding of the written coordinates cannot push a move over.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.slicer.flow import filament_area_mm2
from ipmcfab.specs.printing import PrintProperties

__all__ = ["limited_speed_mm_s", "SPEED_MARGIN"]

#: Fraction of the limit a limited move runs at. assumption: covers the rounding of X, Y
#: (0.001 mm) and E (1e-5 mm) on segments of at least 0.1 mm, which is below 2 %.
SPEED_MARGIN = 0.97


def limited_speed_mm_s(
    area_mm2: ArrayLike,
    nominal_mm_s: float,
    printing: PrintProperties,
    filament_diameter_mm: float,
) -> NDArray[np.float64]:
    """Speed (mm/s) of beads of cross-section ``area_mm2`` (any shape; broadcasts).

    Returns ``min(nominal, margin * Qmax / (A m), margin * feed_max * A_fil / (A m))``.
    """
    melt = np.maximum(np.asarray(area_mm2, dtype=float) * printing.extrusion_multiplier, 1e-12)
    by_flow = printing.max_volumetric_flow_mm3_s / melt
    by_feed = printing.max_filament_feed_mm_s * filament_area_mm2(filament_diameter_mm) / melt
    limit = SPEED_MARGIN * np.minimum(by_flow, by_feed)
    return np.asarray(np.minimum(nominal_mm_s, limit), dtype=float)
