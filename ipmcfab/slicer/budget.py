"""A ceiling on work: estimate a slice's size before slicing, refuse one beyond the bound.

Solid infill lays the part's volume as beads of cross-section ``h s`` (layer height times
bead spacing), so the path is about ``volume / (h s)`` long, and the planned paths, the
G-code lines and the text held in memory grow with that length. A thin layer on a tall part
(``--layer-height-mm 1e-6`` asks for millions of layers) is refused in one line, before any
memory is taken.
"""

from __future__ import annotations

import math

from ipmcfab.errors import SliceError
from ipmcfab.slicer.flow import Flow
from ipmcfab.slicer.meshes import SolidMesh
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.specs.printer import Printer

__all__ = ["estimate_bytes", "check_budget", "MAX_MEMORY_BYTES", "BYTES_PER_PATH_MM"]

#: Most memory a slice may take (bytes). assumption: 2 GB, a tenth of a 24 GB workstation
#: and within a laptop's, as issue 14 asks.
MAX_MEMORY_BYTES = 2 * 1024**3
#: Memory per mm of extruded path (bytes), measured: the peak RSS of slicing a 20 mm sphere
#: rose by 33 MB at 0.1 mm layers (98 m of path) and 59 MB at 0.05 mm (190 m); 26 MB / 93 m.
BYTES_PER_PATH_MM = 280.0
#: Memory per layer beyond its paths (bytes), measured the same way on a 2 x 2 x 60 mm
#: column: 11 MB at 0.1 mm (600 layers), 21 MB at 0.04 mm (1500 layers), less the path's share.
BYTES_PER_LAYER = 9000.0


def estimate_bytes(
    mesh: SolidMesh, settings: SliceSettings, printer: Printer
) -> tuple[float, int, float]:
    """(bytes, layers, path mm): the estimated memory, layer count and path length of a slice."""
    height = float(mesh.extents[2])
    layers = 1 + max(0, math.ceil((height - settings.first_layer_mm()) / settings.layer_height_mm))
    flow = Flow(settings.width_mm(printer.nozzle_diameter_mm), settings.layer_height_mm)
    path_mm = float(abs(mesh.volume)) / (flow.height_mm * flow.spacing_mm)
    return BYTES_PER_PATH_MM * path_mm + BYTES_PER_LAYER * layers, layers, path_mm


def check_budget(mesh: SolidMesh, settings: SliceSettings, printer: Printer, name: str) -> None:
    """Raise :class:`SliceError` when slicing ``mesh`` would take more than the memory bound."""
    size, layers, path_mm = estimate_bytes(mesh, settings, printer)
    if size > MAX_MEMORY_BYTES:
        raise SliceError(
            f"slicing {name} at layer_height_mm = {settings.layer_height_mm:g} would plan "
            f"{layers} layers and {path_mm / 1000:.0f} m of beads, about {size / 1024**3:.1f} GB "
            f"(the bound is {MAX_MEMORY_BYTES / 1024**3:.0f} GB): use thicker layers",
            field="layer_height_mm",
        )
