"""What a build produced: one result object per part, the robot's extras, and the whole build.

File paths are relative to the build folder (``parts/gripper/gripper.gcode``), so a result
still describes the folder after it has been moved.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ipmcfab.estimate.table import ParameterRow
from ipmcfab.process.protocol import Protocol
from ipmcfab.slicer.analysis import GcodeInfo
from ipmcfab.slicer.mask import MaskPlan

__all__ = [
    "PartBuild",
    "GaitBuild",
    "RobotBuild",
    "TimelineRow",
    "Timeline",
    "BuildResult",
    "CalibrationRecord",
]


@dataclass(frozen=True)
class PartBuild:
    """One distinct part: its files, its G-code summary and its own wet protocol.

    copies : how many the robot needs (1 for a lone part). roles : for each copy, where it
    goes (``"leg 1 (rear)"``). files : role -> relative path (``stl``, ``regions_ply``,
    ``regions_json``, ``gcode``, ``preview``, ``gcode_info``, ``protocol_md``,
    ``protocol_json``). volume_mm3, plated_area_mm2 : from the mesh. mask_plan : the printed
    mask's plan (``build --mask-material``), else None.
    """

    name: str
    kind: str
    copies: int
    roles: tuple[str, ...]
    files: dict[str, str]
    gcode_info: GcodeInfo
    protocol: Protocol
    volume_mm3: float
    plated_area_mm2: float
    mask_plan: MaskPlan | None = None


@dataclass(frozen=True)
class GaitBuild:
    """A gait proposed by Bayesian optimisation on the robot's dynamics model.

    actuators : names in phase order (body 1 first, its phase the 0 deg reference).
    phases_deg : (n_actuators,) the proposed gait. speed_cm_min : its simulated speed.
    observed_cm_min, recommended_cm_min : (evaluations,) the speed of each evaluated gait and
    of the recommendation after each evaluation. paper_phases_deg / paper_speed_cm_min : the
    paper's optimised gait (Table 2) for this chain on the same model, when the paper gives
    one. parameters : "measured" or "estimate" (what the model was built from). grip : the
    legs' Coulomb balance in words (``ipmcfab.dynamics.grip``), "" when not checked.
    files : ``trajectory``, ``convergence``, ``waveforms``, ``gait_json``.
    """

    actuators: tuple[str, ...]
    phases_deg: NDArray[np.float64]
    speed_cm_min: float
    method: str
    evaluations: int
    seed: int
    observed_cm_min: NDArray[np.float64]
    recommended_cm_min: NDArray[np.float64]
    amplitude_v: float
    frequency_hz: float
    duration_s: float
    sample_rate_hz: float
    parameters: str
    paper_phases_deg: tuple[float, ...] | None
    paper_speed_cm_min: float | None
    files: dict[str, str]
    grip: str = ""


@dataclass(frozen=True)
class RobotBuild:
    """The robot: its assembly, its actuator table, its batch wet protocol and its gait.

    rows : estimated rows (bodies, legs) then the measured Table 1 rows, in the same order.
    protocol : every printed piece through one set of baths (the process module's robot plan).
    files : ``assembly``, ``parameters_json``, ``parameters_txt``, ``protocol_md``,
    ``protocol_json``.
    """

    name: str
    chain: str
    modules: tuple[str, ...]
    rows: tuple[ParameterRow, ...]
    protocol: Protocol
    gait: GaitBuild
    files: dict[str, str]


@dataclass(frozen=True)
class TimelineRow:
    """One line of the timeline: what happens, when it starts and how long it takes (min)."""

    label: str
    stage: str
    start_min: float
    duration_min: float
    hands_on_min: float
    detail: str = ""

    @property
    def end_min(self) -> float:
        """When it ends (min from the start of the first print)."""
        return self.start_min + self.duration_min


@dataclass(frozen=True)
class Timeline:
    """From the first print to a plated, segmented part: rows in order and the totals (min)."""

    rows: tuple[TimelineRow, ...]

    @property
    def total_min(self) -> float:
        """Wall-clock minutes from the first print to the end of the last step."""
        return max((r.end_min for r in self.rows), default=0.0)

    @property
    def hands_on_min(self) -> float:
        """Attended minutes over all rows."""
        return float(sum(r.hands_on_min for r in self.rows))

    def stage_min(self, stage: str) -> float:
        """Wall-clock minutes of the rows of one stage (``print``, ``hydrolysis``, ...)."""
        return float(sum(r.duration_min for r in self.rows if r.stage == stage))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready rows and totals."""
        return {
            "rows": [
                {
                    "label": r.label,
                    "stage": r.stage,
                    "start_min": r.start_min,
                    "duration_min": r.duration_min,
                    "hands_on_min": r.hands_on_min,
                    "detail": r.detail,
                }
                for r in self.rows
            ],
            "total_min": self.total_min,
            "hands_on_min": self.hands_on_min,
        }


@dataclass(frozen=True)
class CalibrationRecord:
    """The calibration a build used: its file (as given), the file's SHA-256, its provenance."""

    path: str
    sha256: str
    provenance: str

    def as_dict(self) -> dict[str, str]:
        """JSON-ready."""
        return {"path": self.path, "sha256": self.sha256, "provenance": self.provenance}


@dataclass(frozen=True)
class BuildResult:
    """Everything ``ipmcfab build`` made.

    input : what was built (as given). kind : "robot" or "part". out_dir : the build folder.
    files : every file written, relative to ``out_dir``, sorted. calibration : the
    calibration the robot's parameters were estimated with, None for the material's own.
    """

    input: str
    kind: Literal["robot", "part"]
    name: str
    out_dir: Path
    seed: int
    parts: tuple[PartBuild, ...]
    robot: RobotBuild | None
    timeline: Timeline
    files: tuple[str, ...]
    calibration: CalibrationRecord | None = None
