"""One gait optimisation of a robot, as ``ipmcfab optimize`` runs it (and a notebook can).

The objective is the robot's dynamics model (optionally with the paper's additive noise) or, with
``plant=True``, the simulated robot with stiction, noise and degradation. Methods: ``bo``
(paper Alg. 1), ``bo-residual`` (Alg. 2: the dynamics model as the GP's prior mean, learned
as ``a m + b``; on the plant, the model with stiction, smoothed: ``model_prior.py``),
``pg`` (Kohl and Stone) and ``random``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics import LoadedRobot, load_robot
from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import BestObserved, ShrinkingTarget, TargetRule
from ipmcfab.learning.gp import MeanFunction
from ipmcfab.learning.model_prior import ModelSource
from ipmcfab.learning.objective import GridOptimum, grid_optimum, noise_std
from ipmcfab.learning.robots import model_objective, plant_objective
from ipmcfab.learning.runner import (
    METHODS,
    RunResult,
    check_evaluations,
    make_optimizer,
    run_optimization,
)
from ipmcfab.progress import ProgressCallback

__all__ = [
    "CLI_METHODS",
    "GaitOptimization",
    "parse_target",
    "parse_snr",
    "check_options",
    "optimize_gait",
    "plot_run",
]

FloatArray = NDArray[np.float64]
#: The methods of :data:`~ipmcfab.learning.runner.METHODS` that need nothing but the robot
#: (``bo-transfer`` needs a GP trained in simulation: ``experiment`` and ``campaign`` build one).
CLI_METHODS: tuple[str, ...] = tuple(m for m in METHODS if m != "bo-transfer")


def parse_target(text: str | None) -> tuple[str, float | None]:
    """None (the optimiser's default) | ``best`` | ``shrinking`` | ``known:F`` (F = fraction of
    the best possible, in (0, 1]).

    Returns ``(kind, fraction)``, kind ``"default"`` for None.
    """
    if text is None:
        return "default", None
    t = text.strip().lower()
    if t in ("best", "shrinking"):
        return t, None
    if t.startswith("known:"):
        try:
            fraction = float(t.split(":", 1)[1])
        except ValueError:
            fraction = float("nan")
        if not 0 < fraction <= 1:
            raise OptimizerError(
                f"target {text!r}: known:F needs a fraction 0 < F <= 1 of the best possible speed",
                field="target",
            )
        return "known", fraction
    raise OptimizerError(
        f"target {text!r}: use best, shrinking or known:F (e.g. known:0.95)", field="target"
    )


def parse_snr(text: str) -> float:
    """``inf`` or a positive number (signal-to-noise ratio)."""
    try:
        snr = float(text)
    except ValueError:
        snr = float("nan")
    if not snr > 0:
        raise OptimizerError(
            f"noise_snr {text!r}: use inf or a positive number such as 100 or 10",
            field="noise_snr",
        )
    return snr


@dataclass(frozen=True)
class GaitOptimization:
    """Result of :func:`optimize_gait`.

    Attributes:
        robot: robot name; actuators: every actuator's name (body 1 first, fixed at 0 deg).
        method, target, snr, plant, seed: the settings.
        best_phases_deg: (n_actuators,) recommended gait including body 1's 0 deg.
        best_speed_cm_min: its noise-free speed (model; fresh plant with ``plant``).
        optimum: the dense-grid optimum of the model when it was needed (known target, noise).
        run: the full run (per-evaluation observations and scores).
    """

    robot: str
    actuators: tuple[str, ...]
    method: str
    target: str | None
    snr: float
    plant: bool
    seed: int
    best_phases_deg: FloatArray
    best_speed_cm_min: float
    optimum: GridOptimum | None
    run: RunResult


def check_options(
    method: str, target: str | None, evaluations: int, snr: float, plant: bool
) -> None:
    """Validate :func:`optimize_gait`'s options before any work (one-line OptimizerError)."""
    if method not in CLI_METHODS:
        raise OptimizerError(
            f"method {method!r} is unknown: use one of {', '.join(CLI_METHODS)}", field="method"
        )
    kind, _ = parse_target(target)
    if kind != "default" and method not in ("bo", "bo-residual"):
        raise OptimizerError(
            f"target {target} applies to bo and bo-residual, not {method}", field="target"
        )
    check_evaluations(evaluations, "evaluations")
    if plant and not np.isinf(snr):
        raise OptimizerError(
            "noise_snr applies to the model; the plant has its own noise", field="noise_snr"
        )


def optimize_gait(
    robot: str | LoadedRobot,
    method: str = "bo",
    target: str | None = None,
    evaluations: int = 40,
    snr: float = float("inf"),
    seed: int = 0,
    plant: bool = False,
    progress: ProgressCallback | None = None,
) -> GaitOptimization:
    """Optimise the free phases of ``robot``'s gait.

    Args:
        robot: preset name, robot TOML path or chain (``LBBL``), or a loaded robot.
        method: one of :data:`CLI_METHODS`.
        target: see :func:`parse_target` (BO methods only); None keeps the optimiser's own.
        evaluations: number of trials.
        snr: noise of the model objective (inf = none); not allowed with ``plant``.
        seed: seeds the optimiser and the noise.
        plant: optimise the simulated robot (stiction, noise, degradation) instead.
        progress: called after each evaluation.
    """
    check_options(method, target, evaluations, snr, plant)
    if seed < 0:  # numpy's generators take only non-negative seeds
        raise OptimizerError(f"seed must be a non-negative integer, got {seed}", field="seed")
    kind, fraction = parse_target(target)
    rob = robot if isinstance(robot, LoadedRobot) else load_robot(robot)
    objective = model_objective(rob)
    optimum = None
    if kind == "known" or not np.isinf(snr):
        optimum = grid_optimum(objective)
    target_value: float | TargetRule | None = None
    if kind == "known" and optimum is not None and fraction is not None:
        target_value = fraction * optimum.speed_cm_min
    elif kind == "shrinking":
        target_value = ShrinkingTarget()
    elif kind == "best":
        target_value = BestObserved()
    initial = np.zeros(objective.n_free)
    # On the plant, the model prior is the model with stiction, smoothed (model_prior.py); on
    # the model itself, the model's own speed.
    model: MeanFunction | ModelSource | None = None
    if method == "bo-residual":
        model = ModelSource(rob.model) if plant else objective.true_speed
    optimizer = make_optimizer(
        method,
        objective.bounds,
        objective.periodic,
        seed,
        initial=initial,
        target=target_value,
        model=model,
    )
    if plant:
        p = plant_objective(rob, robot_seed=seed)
        measure, score = p.measure, p.score
    else:
        noisy = objective.with_noise(
            0.0 if optimum is None else noise_std(optimum.speed_cm_min, snr)
        )
        rng = np.random.default_rng([seed, 1])

        def measure(X: FloatArray) -> FloatArray:
            return noisy.measure(X, rng)

        score = objective.true_speed
    run = run_optimization(
        optimizer, measure, score, evaluations, initial=initial, progress=progress, label=method
    )
    gait, speed = run.best_recommendation
    return GaitOptimization(
        robot=rob.name,
        actuators=rob.actuators,
        method=method,
        target=target,
        snr=snr,
        plant=plant,
        seed=seed,
        best_phases_deg=np.concatenate([[0.0], gait]),
        best_speed_cm_min=speed,
        optimum=optimum,
        run=run,
    )


def plot_run(result: GaitOptimization, path: str | Path) -> Path:
    """Write a convergence plot (measured speed and recommended gait's speed per evaluation)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ipmcfab.io import atomic_write_bytes

    run = result.run
    n = np.arange(1, len(run.observed) + 1)
    fig = Figure(figsize=(6, 4))
    FigureCanvasAgg(fig)  # its own canvas: no pyplot, no global backend
    ax = fig.subplots()
    ax.plot(n, run.observed, "o", ms=3, label="measured")
    ax.plot(n, run.score, "-", lw=2, label="recommended gait (noise-free)")
    if result.optimum is not None:
        ax.axhline(
            0.95 * result.optimum.speed_cm_min,
            color="r",
            ls="--",
            lw=1,
            label="95 % of grid optimum",
        )
    ax.set_xlabel("evaluation")
    ax.set_ylabel("speed (cm/min)")
    ax.set_title(f"{result.robot}: {result.method}, target {result.target or 'default'}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    return atomic_write_bytes(path, buffer.getvalue())
