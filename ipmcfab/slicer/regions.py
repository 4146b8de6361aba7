"""Stage 2, regions: each layer's islands, and which parts of them are top, bottom or solid.

An island is one connected polygon (with its holes). Top is what the layer above does not
cover, bottom what the layer below does not support; ``solid`` is where infill must be dense
whatever the infill density (within ``solid_layers`` of a top or bottom surface).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ipmcfab.slicer.geos import GeosThreads
from ipmcfab.slicer.layers import Layers

__all__ = ["LayerRegions", "layer_regions"]


@dataclass(frozen=True)
class LayerRegions:
    """The regions of one layer (all shapely, mm).

    islands : the connected polygons of the section, largest first.
    top : area not covered by the next layer.  bottom : area not resting on the layer below.
    solid : area that must get solid infill.
    """

    index: int
    top_z_mm: float
    height_mm: float
    islands: tuple[Polygon, ...]
    top: BaseGeometry
    bottom: BaseGeometry
    solid: BaseGeometry

    @property
    def area_mm2(self) -> float:
        """Section area (mm^2)."""
        return float(sum(p.area for p in self.islands))


def _islands(geometry: BaseGeometry) -> tuple[Polygon, ...]:
    parts = [p for p in shapely.get_parts(geometry) if isinstance(p, Polygon) and p.area > 0]
    return tuple(sorted(parts, key=lambda p: -p.area))


def _differences(
    a: NDArray[np.object_], b: NDArray[np.object_], geos: GeosThreads
) -> NDArray[np.object_]:
    """``a - b`` element by element; empty where the two are the same geometry exactly."""
    out = shapely.empty(len(a), geom_type=shapely.GeometryType.POLYGON)
    differ = ~shapely.equals_exact(a, b, tolerance=0.0)
    if differ.any():
        out[differ] = geos(shapely.difference, a[differ], b[differ])
    return out


def layer_regions(
    layers: Layers, solid_layers: int, dense: bool, threads: int = 1
) -> list[LayerRegions]:
    """Split every layer of ``layers`` into islands and top/bottom/solid areas.

    dense : True when infill is 100 % (then ``solid`` is the whole section).
    threads : threads for the tops' and bottoms' GEOS work; the regions do not depend on it.
    """
    n = len(layers)
    sections = list(layers.sections)
    empty = shapely.Polygon()
    # What a layer has that the next one lacks is its top; what it has that the previous one
    # lacks, its bottom. Most neighbours of a prismatic part are identical, vertex for vertex.
    stack = np.array(sections, dtype=object)
    with GeosThreads(threads) as geos:
        tops = [*_differences(stack[:-1], stack[1:], geos), *stack[-1:]]
        bottoms = [*stack[:1], *_differences(stack[1:], stack[:-1], geos)]
    result = []
    for i, section in enumerate(sections):
        top, bottom = tops[i], bottoms[i]
        if dense or solid_layers == 0:
            solid = section if dense else shapely.union(top, bottom)
        else:
            lo, hi = max(0, i - solid_layers), min(n, i + solid_layers + 1)
            inner = section
            for j in range(lo, hi):
                inner = shapely.intersection(inner, sections[j]) if j != i else inner
            if lo == 0 and i - solid_layers < 0 or hi == n and i + solid_layers >= n:
                inner = empty
            solid = shapely.difference(section, inner)
        result.append(
            LayerRegions(
                index=i,
                top_z_mm=float(layers.top_z_mm[i]),
                height_mm=float(layers.height_mm[i]),
                islands=_islands(section),
                top=top,
                bottom=bottom,
                solid=solid,
            )
        )
    return result
