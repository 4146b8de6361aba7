"""The extruded bead: a small immutable value and its one-line formulas.

A bead of width ``w`` and height ``h`` is modelled as a rectangle with semicircular ends
(the model PrusaSlicer documents in ``Flow.cpp``): its cross-section is
``area = h * (w - h * (1 - pi / 4))`` and two neighbouring beads fill the plane without gap or
excess when their centre lines are ``spacing = area / h = w - h * (1 - pi / 4)`` apart.
Filament pushed for a bead of length ``L`` is ``E = L * area * multiplier / filament_area``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ipmcfab.errors import SliceError

__all__ = [
    "Flow",
    "ROUNDING",
    "bead_area_mm2",
    "width_from_area_mm",
    "filament_area_mm2",
]

#: Width lost to the rounded sides of a bead, per mm of height: ``1 - pi / 4``.
ROUNDING = 1.0 - math.pi / 4.0


def filament_area_mm2(diameter_mm: float) -> float:
    """Return the cross-section (mm^2) of filament of ``diameter_mm``."""
    return math.pi * diameter_mm * diameter_mm / 4.0


def bead_area_mm2(width_mm: ArrayLike, height_mm: ArrayLike) -> NDArray[np.float64]:
    """Return the cross-section (mm^2) of beads; arrays broadcast."""
    w = np.asarray(width_mm, dtype=float)
    h = np.asarray(height_mm, dtype=float)
    return np.asarray(h * (w - h * ROUNDING), dtype=float)


def width_from_area_mm(area_mm2: ArrayLike, height_mm: ArrayLike) -> NDArray[np.float64]:
    """Invert :func:`bead_area_mm2`: the width (mm) of a bead of given area and height."""
    a = np.asarray(area_mm2, dtype=float)
    h = np.asarray(height_mm, dtype=float)
    return np.asarray(a / h + h * ROUNDING, dtype=float)


@dataclass(frozen=True)
class Flow:
    """One bead: ``width_mm`` across, ``height_mm`` tall (the layer height).

    Raises :class:`~ipmcfab.errors.SliceError` for a bead that cannot exist (non-positive
    height, or a width no wider than its rounded sides).
    """

    width_mm: float
    height_mm: float

    def __post_init__(self) -> None:
        if not self.height_mm > 0:
            raise SliceError(f"bead height must be > 0 mm, got {self.height_mm}")
        if not self.width_mm > self.height_mm * ROUNDING:
            raise SliceError(
                f"bead width {self.width_mm} mm is too narrow for height {self.height_mm} mm: "
                f"it must exceed {self.height_mm * ROUNDING:.4f} mm"
            )

    @classmethod
    def from_spacing(cls, spacing_mm: float, height_mm: float) -> Flow:
        """Return the bead whose neighbours sit ``spacing_mm`` apart."""
        return cls(width_mm=spacing_mm + height_mm * ROUNDING, height_mm=height_mm)

    @property
    def area_mm2(self) -> float:
        """Cross-section of the bead (mm^2)."""
        return self.height_mm * (self.width_mm - self.height_mm * ROUNDING)

    @property
    def spacing_mm(self) -> float:
        """Centre-to-centre distance of touching beads that leave no void (mm)."""
        return self.area_mm2 / self.height_mm

    def with_width(self, width_mm: float) -> Flow:
        """Return this bead with another width."""
        return replace(self, width_mm=width_mm)

    def with_height(self, height_mm: float) -> Flow:
        """Return this bead with another height."""
        return replace(self, height_mm=height_mm)

    def e_per_mm(self, filament_diameter_mm: float, multiplier: float = 1.0) -> float:
        """Filament length (mm) pushed per mm of bead."""
        return self.area_mm2 * multiplier / filament_area_mm2(filament_diameter_mm)
