"""Slicer: mesh -> layers -> regions -> perimeters/infill/gap fill -> ordered paths -> G-code.

Public API: :func:`slice_part` (a Part or mesh to a :class:`SliceResult`), :func:`slice_input`
(what a user names on the command line), :func:`analyze_gcode` (any G-code file to a
:class:`GcodeInfo`), :func:`compare_footprint` (deposit against the mesh), :class:`Flow`,
:class:`SliceSettings`, :func:`preview_png`.

The names load on first use: ``ipmcfab gcode-info`` needs the G-code reader, not shapely,
manifold3d and the settings models.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ipmcfab.lazy import lazy_names

if TYPE_CHECKING:
    from ipmcfab.slicer.analysis import GcodeInfo, Moves, analyze_gcode, parse_moves
    from ipmcfab.slicer.flow import Flow, bead_area_mm2, width_from_area_mm
    from ipmcfab.slicer.footprint import (
        FootprintReport,
        compare_footprint,
        deposits,
        mesh_section,
    )
    from ipmcfab.slicer.jobs import SliceJob, route_overrides, slice_input
    from ipmcfab.slicer.pipeline import SliceResult, SliceStats, slice_part
    from ipmcfab.slicer.preview import preview_png
    from ipmcfab.slicer.settings import SliceSettings

#: Where each public name lives.
_HOME = {
    "GcodeInfo": "analysis",
    "Moves": "analysis",
    "analyze_gcode": "analysis",
    "parse_moves": "analysis",
    "Flow": "flow",
    "bead_area_mm2": "flow",
    "width_from_area_mm": "flow",
    "FootprintReport": "footprint",
    "compare_footprint": "footprint",
    "deposits": "footprint",
    "mesh_section": "footprint",
    "SliceJob": "jobs",
    "route_overrides": "jobs",
    "slice_input": "jobs",
    "SliceResult": "pipeline",
    "SliceStats": "pipeline",
    "slice_part": "pipeline",
    "preview_png": "preview",
    "SliceSettings": "settings",
}


__getattr__ = lazy_names(__name__, _HOME)


__all__ = [
    "slice_part",
    "slice_input",
    "SliceResult",
    "SliceStats",
    "SliceJob",
    "SliceSettings",
    "route_overrides",
    "analyze_gcode",
    "parse_moves",
    "GcodeInfo",
    "Moves",
    "compare_footprint",
    "deposits",
    "mesh_section",
    "FootprintReport",
    "Flow",
    "bead_area_mm2",
    "width_from_area_mm",
    "preview_png",
]
