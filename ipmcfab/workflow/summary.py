"""``build.json``: the build's numbers for programs (no dates, no wall-clock times)."""

from __future__ import annotations

from typing import Any

# The one duration formatter (``1393.8`` -> ``"23 h 14 min"``), the wet protocol's own.
from ipmcfab.process.render import hours as hours_text
from ipmcfab.workflow.results import BuildResult
from ipmcfab.workflow.robot import gait_document

__all__ = ["summary_document", "hours_text"]


def summary_document(result: BuildResult, marker: str, version: str) -> dict[str, Any]:
    """Every number the report shows, as a JSON-ready dict.

    marker : the ``generator`` tag that lets a later build replace this folder.
    """
    parts = [
        {
            "name": p.name,
            "kind": p.kind,
            "copies": p.copies,
            "roles": list(p.roles),
            "volume_mm3": p.volume_mm3,
            "plated_area_mm2": p.plated_area_mm2,
            "gcode_info": p.gcode_info.as_dict(),
            "protocol_total_min": p.protocol.total_min,
            "protocol_hands_on_min": p.protocol.hands_on_min,
            "hydrolysis_depth_um": p.protocol.hydrolysis.depth_um,
            "files": p.files,
        }
        for p in result.parts
    ]
    doc: dict[str, Any] = {
        "generator": marker,
        "ipmcfab_version": version,
        "input": result.input,
        "kind": result.kind,
        "name": result.name,
        "seed": result.seed,
        "parts": parts,
        "timeline": result.timeline.as_dict(),
        "robot": None,
        "calibration": None if result.calibration is None else result.calibration.as_dict(),
        "files": list(result.files),
    }
    if result.robot is not None:
        r = result.robot
        doc["robot"] = {
            "name": r.name,
            "chain": r.chain,
            "protocol_total_min": r.protocol.total_min,
            "protocol_hands_on_min": r.protocol.hands_on_min,
            "parameters": [row.as_dict() for row in r.rows],
            "gait": gait_document(r.gait),
            "files": {**r.files, **r.gait.files},
        }
    return doc
