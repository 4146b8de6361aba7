"""Build stages of a robot: assembly, actuator table, a gait proposed by Bayesian optimisation.

The gait is optimised on the robot's dynamics model (``ipmcfab.learning.optimize``'s
``optimize_gait``, method ``bo``, the paper's Alg. 1) with a bounded number of evaluations and
a seed, then simulated once more for its trajectory (``ipmcfab.dynamics``) and sampled as
drive waveforms (``ipmcfab.learning.waveforms``). Everything goes under ``robot/``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ipmcfab.dynamics import (
    DEFAULT_DRIVE,
    PAPER_LBBL_PHASES_DEG,
    PAPER_LBLBL_PHASES_DEG,
    load_robot,
    simulate,
    simulate_speeds,
)
from ipmcfab.dynamics.grip import grip_check
from ipmcfab.dynamics.plot import plot_trajectory
from ipmcfab.estimate import ParameterRow, estimate_robot, format_parameter_table, parameter_table
from ipmcfab.geometry import Assembly, assembly_file
from ipmcfab.learning.optimize import optimize_gait, plot_run
from ipmcfab.learning.threads import one_blas_thread
from ipmcfab.learning.waveforms import drive_waveforms, waveforms_csv
from ipmcfab.progress import ProgressCallback
from ipmcfab.workflow.parts import json_text, write_file
from ipmcfab.workflow.results import GaitBuild

__all__ = [
    "ROBOT_FOLDER",
    "DEFAULT_EVALUATIONS",
    "WAVEFORM_SAMPLE_RATE_HZ",
    "PAPER_GAITS",
    "assembly_stage",
    "parameter_stage",
    "paired_rows",
    "gait_stage",
    "gait_document",
]

ROBOT_FOLDER = "robot"

#: Evaluations of the gait optimisation. assumption: on the robot the paper's BO converged
#: after 15-20 evaluations (Results, Fig. 9), but on the model from a zero gait the learning
#: package's BO needs more; 60 cost about 3 s of CPU.
DEFAULT_EVALUATIONS = 60

#: Samples per second of the drive waveforms. assumption: 1000 samples per 20 s period of the
#: 0.05 Hz drive; successive samples differ by at most 2 pi f A / rate = 19 mV at 3 V, far
#: below what the actuators (tau ~ 1-10 s) can follow; a DAQ may resample it.
WAVEFORM_SAMPLE_RATE_HZ = 50.0

#: The paper's optimised gaits (Table 2) by chain, for comparison on the same model.
PAPER_GAITS: dict[str, tuple[float, ...]] = {
    "LBBL": tuple(PAPER_LBBL_PHASES_DEG),
    "LBLBL": tuple(PAPER_LBLBL_PHASES_DEG),
}


def assembly_stage(assembly: Assembly, out: Path) -> dict[str, str]:
    """Write the robot's 3MF assembly (each distinct part once, one build item per module)."""
    files = assembly_file(assembly.name, assembly.parts, assembly.modules)
    ((name, data),) = files.items()
    return {"assembly": write_file(out, f"{ROBOT_FOLDER}/{name}", data)}


def parameter_stage(
    assembly: Assembly, spec_path: Path, out: Path, calibration: Path | None = None
) -> tuple[tuple[ParameterRow, ...], dict[str, str]]:
    """Estimate the robot's actuators from its parts, beside the measured Table 1 rows
    (``calibration``: with that calibration's constants and covariance).

    Returns the rows of :func:`ipmcfab.estimate.parameter_table` (estimates, then measured)
    and writes them as JSON and as the plain-text table ``ipmcfab estimate`` prints.
    """
    spec = assembly.spec
    parts = (assembly.parts["body"], assembly.parts["leg"]) if "leg" in assembly.parts else None
    estimate = estimate_robot(spec, spec_path, None, parts, calibration)
    rows = parameter_table(spec, spec_path, estimate=estimate)
    doc = {"robot": spec.name, "chain": spec.chain, "rows": [r.as_dict() for r in rows]}
    files = {
        "parameters_json": write_file(out, f"{ROBOT_FOLDER}/parameters.json", json_text(doc)),
        "parameters_txt": write_file(
            out, f"{ROBOT_FOLDER}/parameters.txt", format_parameter_table(rows) + "\n"
        ),
    }
    return rows, files


def paired_rows(
    rows: tuple[ParameterRow, ...],
) -> list[tuple[ParameterRow, ParameterRow | None]]:
    """Each estimated row with the measured row of the same actuator (None if Table 1 lacks it).

    :func:`~ipmcfab.estimate.parameter_table` lists the estimates (bodies, legs) and then the
    measured rows in the same actuator order.
    """
    estimated = [r for r in rows if not r.source.startswith("measured")]
    measured = [r for r in rows if r.source.startswith("measured")]
    if len(measured) != len(estimated):
        return [(r, None) for r in estimated]
    return list(zip(estimated, measured, strict=True))


def gait_stage(
    assembly: Assembly,
    spec_path: Path,
    out: Path,
    seed: int,
    evaluations: int = DEFAULT_EVALUATIONS,
    progress: ProgressCallback | None = None,
    calibration: Path | None = None,
) -> GaitBuild:
    """Optimise a gait by BO on the model, plot it, and write its waveforms.

    The objective is the simulated speed of a run from rest with the paper's drive (3 V,
    0.05 Hz, 60 s: ``ipmcfab.dynamics.DEFAULT_DRIVE``); body 1's phase is the 0 deg reference.
    The optimiser keeps its own default acquisition and target. The robot is loaded once.
    Writes ``robot/gait.json``, ``gait-trajectory.png`` (Fig. 8-like: rear, central, front
    positions), ``gait-convergence.png`` and ``waveforms.csv``.
    """
    spec = assembly.spec
    robot = load_robot(str(spec_path), calibration=calibration)
    drive = DEFAULT_DRIVE
    with one_blas_thread():
        run = optimize_gait(robot, "bo", None, evaluations, seed=seed, progress=progress)
    phases = np.asarray(run.best_phases_deg, dtype=float)
    trajectory = simulate(robot.model, phases, drive)
    paper = PAPER_GAITS.get(spec.chain)
    paper_speed = None if paper is None else float(simulate_speeds(robot.model, [paper], drive)[0])
    folder = out / ROBOT_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    plot_trajectory(
        trajectory,
        folder / "gait-trajectory.png",
        title=f"{spec.name}, proposed gait: {trajectory.speed_cm_min:.2f} cm/min (model)",
    )
    plot_run(run, folder / "gait-convergence.png")
    waves = drive_waveforms(
        phases,
        drive.amplitude_v,
        drive.frequency_hz,
        drive.duration_s,
        WAVEFORM_SAMPLE_RATE_HZ,
        run.actuators,
    )
    files = {
        "trajectory": f"{ROBOT_FOLDER}/gait-trajectory.png",
        "convergence": f"{ROBOT_FOLDER}/gait-convergence.png",
        "waveforms": write_file(out, f"{ROBOT_FOLDER}/waveforms.csv", waveforms_csv(waves)),
    }
    gait = GaitBuild(
        actuators=tuple(run.actuators),
        phases_deg=phases,
        speed_cm_min=float(run.best_speed_cm_min),
        method=run.method,
        evaluations=evaluations,
        seed=seed,
        observed_cm_min=np.asarray(run.run.observed, dtype=float),
        recommended_cm_min=np.asarray(run.run.score, dtype=float),
        amplitude_v=float(np.mean(drive.amplitude_v)),
        frequency_hz=drive.frequency_hz,
        duration_s=drive.duration_s,
        sample_rate_hz=WAVEFORM_SAMPLE_RATE_HZ,
        parameters=robot.parameters,
        paper_phases_deg=paper,
        paper_speed_cm_min=paper_speed,
        files=files,
        grip=grip_check(robot.model, drive).message,
    )
    files["gait_json"] = write_file(
        out, f"{ROBOT_FOLDER}/gait.json", json_text(gait_document(gait))
    )
    return gait


def gait_document(gait: GaitBuild) -> dict[str, object]:
    """The gait as JSON: the proposed phases, the drive, every evaluation (no wall-clock time)."""
    return {
        "method": gait.method,
        "evaluations": gait.evaluations,
        "seed": gait.seed,
        "parameters": gait.parameters,
        "phases_deg": dict(zip(gait.actuators, gait.phases_deg.tolist(), strict=True)),
        "speed_cm_min": gait.speed_cm_min,
        "amplitude_v": gait.amplitude_v,
        "frequency_hz": gait.frequency_hz,
        "duration_s": gait.duration_s,
        "waveform_sample_rate_hz": gait.sample_rate_hz,
        "paper_phases_deg": None
        if gait.paper_phases_deg is None
        else dict(zip(gait.actuators, gait.paper_phases_deg, strict=True)),
        "paper_gait_speed_cm_min": gait.paper_speed_cm_min,
        "grip": gait.grip,
        "observed_cm_min": gait.observed_cm_min.tolist(),
        "recommended_cm_min": gait.recommended_cm_min.tolist(),
    }
