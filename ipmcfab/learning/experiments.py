"""The paper's two hypotheses, re-run on the simulated LBBL robot ("Simulation results", Fig. 6;
"Experiment results", Fig. 9).

Design (paper: three methods, three noise levels, two initial conditions, repeated trials):

- **Model part** (H1, H2a): PG, BO with T = best observed and BO with T = 95 % of the best
  possible speed, on the dynamics model of LBBL, at no noise, SNR 100 and SNR 10 (noise standard
  deviation = best possible speed / SNR), from two initial gaits, over ``seeds`` repeats.
- **Plant part** (H2b): BO from a uniform prior against BO whose prior is the GP trained in
  simulation, on the simulated robot with stiction, noise and degradation (``RobotPlant``),
  ``plant_seeds`` runs per method (at least 30 by default, so the intervals can decide).

Progress is scored on the noise-free value of the gait each method would recommend after each
evaluation (:mod:`ipmcfab.learning.runner`). "Evaluations to reach 95 %" is the first
evaluation whose recommendation reaches 95 % of the optimum found by a dense grid; a run that
never does is censored at ``budget + 1`` in medians and quartiles (reported as ">budget").
Verdicts come with bootstrap intervals (:mod:`ipmcfab.learning.experiment_stats`).

Runs are independent: they go to a ``concurrent.futures.ProcessPoolExecutor`` of ``jobs``
workers (one BLAS thread each). Every run is seeded from its own labels (seed, initial gait,
noise level), never from shared state, and results are put back in the design's order, so any
number of workers gives the same results.
"""

from __future__ import annotations

import concurrent.futures
import functools
import os
import platform
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ipmcfab.dynamics import LoadedRobot
from ipmcfab.errors import OptimizerError
from ipmcfab.learning.acquisition import BestObserved
from ipmcfab.learning.experiment_stats import (
    Criterion,
    Interval,
    bootstrap_fraction,
    bootstrap_median,
    combine_all,
    combine_criteria,
    compare_areas,
    compare_medians,
    first_hits,
    format_count,
)
from ipmcfab.learning.objective import (
    MAX_GRID_GAITS,
    GridOptimum,
    grid_optimum,
    grid_size,
    noise_std,
)
from ipmcfab.learning.robots import model_objective, plant_objective
from ipmcfab.learning.runner import (
    RunResult,
    check_evaluations,
    make_optimizer,
    run_optimization,
)
from ipmcfab.learning.transfer import fit_simulation_prior
from ipmcfab.progress import ProgressCallback, report

__all__ = [
    "HypothesisDesign",
    "ExperimentRun",
    "HypothesisResults",
    "SummaryRow",
    "Verdict",
    "Comparison",
    "compare",
    "run_hypotheses",
    "default_jobs",
    "environment",
    "summarize",
    "verdicts",
    "PG",
    "BO_BEST",
    "BO_KNOWN",
    "BO_UNIFORM",
    "BO_SIM_PRIOR",
]

FloatArray = NDArray[np.float64]

PG = "PG"
BO_BEST = "BO, T = best observed"
BO_KNOWN = "BO, T = 95 % of best possible"
BO_UNIFORM = "BO, uniform prior (plant)"
BO_SIM_PRIOR = "BO, sim-trained GP prior (plant)"
LEVELS = (0.90, 0.95)
#: assumption: the plant simulates one gait at a time (~6 ms of CPU each here,
#: ``benchmarks/dynamics.py --ceilings``), so its grid is capped
#: lower than the model's: 5000 gaits is under a minute (the default 30 deg grid is 1728).
MAX_PLANT_GRID_GAITS = 5000
#: assumption: repeats per method and noise level; the paper's figures use tens, and every
#: repeat is ~20 runs of the design.
MAX_SEEDS = 100


def _snr_label(snr: float) -> str:
    return "none" if np.isinf(snr) else f"SNR {snr:g}"


@dataclass(frozen=True)
class HypothesisDesign:
    """What to run. Budgets and initial gaits are assumptions (the paper gives neither):
    PG gets more trials because each of its steps costs ``t`` of them and trials are cheap in
    simulation; the two initial gaits (all free phases 0 deg, all 180 deg) were fixed before
    any run. The plant part uses one physical robot (``plant_robot_seed``: its actuator scatter
    and noise sequence), like the paper's single robot; repeats differ in the optimiser's seed.
    Its optimum is a coarser grid (``plant_grid_step_deg``, refined twice) because the plant
    simulates one gait at a time."""

    seeds: int = 10
    plant_seeds: int = 30
    snrs: tuple[float, ...] = (float("inf"), 100.0, 10.0)
    initial_gaits_deg: tuple[tuple[float, ...], ...] = ((0.0, 0.0, 0.0), (180.0, 180.0, 180.0))
    bo_evaluations: int = 50
    pg_evaluations: int = 200
    plant_evaluations: int = 40
    known_fraction: float = 0.95
    grid_step_deg: float = 15.0
    plant: bool = True
    plant_robot_seed: int = 0
    plant_grid_step_deg: float = 30.0

    def __post_init__(self) -> None:
        for name in ("seeds", "plant_seeds"):
            if not 1 <= getattr(self, name) <= MAX_SEEDS:
                raise OptimizerError(
                    f"{name} must be within 1-{MAX_SEEDS}, got {getattr(self, name)}", field=name
                )
        for name in ("bo_evaluations", "pg_evaluations", "plant_evaluations"):
            if getattr(self, name) < 2:
                raise OptimizerError(f"{name} must be >= 2, got {getattr(self, name)}", field=name)
            check_evaluations(getattr(self, name), name)
        for name in ("grid_step_deg", "plant_grid_step_deg"):
            step = getattr(self, name)
            if not (np.isfinite(step) and 0 < step <= 120):
                raise OptimizerError(f"{name} must be in (0, 120] deg, got {step}", field=name)
        if not 0 < self.known_fraction <= 1:
            raise OptimizerError(
                f"known_fraction must be in (0, 1], got {self.known_fraction}",
                field="known_fraction",
            )

    def check_grids(self, n_free: int) -> None:
        """Refuse grids too large to finish, before any run (``n_free`` phases per gait).

        Raises:
            OptimizerError: naming ``grid_step_deg`` or ``plant_grid_step_deg``.
        """
        limits = [("grid_step_deg", MAX_GRID_GAITS, "fast simulator")]
        if self.plant:
            limits.append(("plant_grid_step_deg", MAX_PLANT_GRID_GAITS, "plant, one at a time"))
        for name, limit, what in limits:
            step = getattr(self, name)
            size = grid_size(n_free, step)
            if size > limit:
                raise OptimizerError(
                    f"{name} {step:g} gives a grid of {size:.3g} gaits over {n_free} phases, more "
                    f"than the {limit:,} the {what} scores in about a minute: use a coarser step",
                    field=name,
                )

    def n_runs(self) -> int:
        """Number of runs in the design (for progress)."""
        model_runs = 3 * len(self.snrs) * len(self.initial_gaits_deg) * self.seeds
        return model_runs + (2 * self.plant_seeds if self.plant else 0)


@dataclass(frozen=True)
class ExperimentRun:
    """One run of the design with its labels."""

    part: str  # "model" or "plant"
    method: str
    noise: str
    initial: int
    seed: int
    budget: int
    result: RunResult


@dataclass(frozen=True)
class HypothesisResults:
    """Everything :func:`run_hypotheses` measured."""

    design: HypothesisDesign
    robot: str
    optimum: GridOptimum
    plant_optimum: GridOptimum | None
    runs: tuple[ExperimentRun, ...]
    seconds: float
    interrupted: bool = False
    notes: tuple[str, ...] = field(default_factory=tuple)
    jobs: int = 1
    environment: dict[str, Any] = field(default_factory=dict)
    cpu_seconds: float = 0.0


@dataclass(frozen=True)
class SummaryRow:
    """Evaluations to reach 90 % / 95 % of the optimum for one method and noise level."""

    part: str
    method: str
    noise: str
    n_runs: int
    budget: int
    reached_90: int
    reached_95: int
    median_90: float
    iqr_90: tuple[float, float]
    median_95: float
    iqr_95: tuple[float, float]
    final_fraction_median: float
    median_90_ci: Interval | None = None
    median_95_ci: Interval | None = None
    reached_90_ci: Interval | None = None
    reached_95_ci: Interval | None = None


@dataclass(frozen=True)
class Comparison:
    """One case of a hypothesis (one noise level): A against B on every criterion."""

    noise: str
    method_a: str
    method_b: str
    criteria: tuple[Criterion, ...]
    outcome: str


@dataclass(frozen=True)
class Verdict:
    """A hypothesis, its outcome ("holds", "does not hold", "undecided"), the comparisons
    behind it and a one-line account of them."""

    name: str
    statement: str
    outcome: str
    detail: str
    comparisons: tuple[Comparison, ...] = ()

    @property
    def holds(self) -> bool:
        """Whether every interval supports the claim."""
        return self.outcome == "holds"


@dataclass(frozen=True)
class _ModelTask:
    """One model run: method, noise level, initial gait, seed."""

    method: str
    snr: float
    initial: int
    seed: int


@dataclass(frozen=True)
class _PlantTask:
    """One plant run (method, seed) and, when the model part has it, its simulation run."""

    method: str
    seed: int
    sim: RunResult | None


@dataclass(frozen=True)
class _PlantOptimumTask:
    """The fresh plant's grid optimum (scored one gait at a time, so worth a worker)."""


_Task = _ModelTask | _PlantTask | _PlantOptimumTask
_MODEL_METHODS = (PG, BO_BEST, BO_KNOWN)


def _model_run(
    robot: LoadedRobot, design: HypothesisDesign, best: float, task: _ModelTask
) -> ExperimentRun:
    objective = model_objective(robot)
    noisy = objective.with_noise(noise_std(best, task.snr))
    initial = np.asarray(design.initial_gaits_deg[task.initial], dtype=float)
    # The paper's two PI targets, passed explicitly: these are named baselines, whatever the
    # optimiser's own default target is.
    name, target, budget = {
        PG: ("pg", None, design.pg_evaluations),
        BO_BEST: ("bo", BestObserved(), design.bo_evaluations),
        BO_KNOWN: ("bo", design.known_fraction * best, design.bo_evaluations),
    }[task.method]
    rng = np.random.default_rng([task.seed, task.initial, int(min(task.snr, 1e9))])
    optimizer = make_optimizer(
        name, noisy.bounds, noisy.periodic, task.seed, initial=initial, target=target
    )
    result = run_optimization(
        optimizer,
        functools.partial(noisy.measure, rng=rng),
        objective.true_speed,
        budget,
        initial=initial,
    )
    return ExperimentRun(
        "model", task.method, _snr_label(task.snr), task.initial, task.seed, budget, result
    )


def _plant_run(
    robot: LoadedRobot, design: HypothesisDesign, best: float, task: _PlantTask
) -> ExperimentRun:
    objective = model_objective(robot)
    sim = task.sim
    if sim is None:
        # The same run the model part would have made for this seed (noise-free, known
        # target, initial gait 0): a plant seed beyond the model's seeds makes its own.
        own = _model_run(robot, design, best, _ModelTask(BO_KNOWN, float("inf"), 0, task.seed))
        sim = own.result
    # The simulation GP: the noise-free known-target BO run on the model from gait 0.
    prior = fit_simulation_prior(
        sim.evaluated, sim.observed, objective.bounds, objective.periodic, seed=task.seed
    )
    initial = np.asarray(design.initial_gaits_deg[0], dtype=float)
    plant = plant_objective(robot, robot_seed=design.plant_robot_seed)
    optimizer = make_optimizer(
        "bo" if task.method == BO_UNIFORM else "bo-transfer",
        objective.bounds,
        objective.periodic,
        task.seed,
        initial=initial,
        target=BestObserved(),  # the paper's H2b compares priors under T = best observed
        sim_prior=prior,
    )
    result = run_optimization(
        optimizer, plant.measure, plant.score, design.plant_evaluations, initial=initial
    )
    return ExperimentRun(
        "plant", task.method, "plant", 0, task.seed, design.plant_evaluations, result
    )


def _run_task(
    robot: LoadedRobot, design: HypothesisDesign, best: float, task: _Task
) -> ExperimentRun | GridOptimum:
    """Run one task (in a worker or in-process); everything it needs comes with it."""
    if isinstance(task, _ModelTask):
        return _model_run(robot, design, best, task)
    if isinstance(task, _PlantTask):
        return _plant_run(robot, design, best, task)
    fresh = plant_objective(robot, robot_seed=design.plant_robot_seed).fresh
    return grid_optimum(fresh, design.plant_grid_step_deg, max_gaits=MAX_PLANT_GRID_GAITS)


def _init_worker() -> None:
    """A worker: one BLAS thread (the GP's matrices are small; see ``threads.py``), and Ctrl-C
    left to the parent, which stops the pool and keeps what finished."""
    from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

    threadpool_limits(limits=1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _cpu_seconds() -> float:
    """CPU time (user + system) of this process and of its finished children (the workers)."""
    import resource

    total = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        usage = resource.getrusage(who)
        total += usage.ru_utime + usage.ru_stime
    return total


def default_jobs() -> int:
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def environment(jobs: int) -> dict[str, Any]:
    """The versions and the machine a result was measured with (for ``hypotheses.json``)."""

    def version(name: str) -> str:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "not installed"

    return {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": version("scipy"),
        "ipmcfab": version("ipmcfab"),
        "threadpoolctl": version("threadpoolctl"),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cpu_count": os.cpu_count(),
        "jobs": jobs,
    }


def _execute(
    tasks: list[_Task],
    work: Callable[[_Task], ExperimentRun | GridOptimum],
    jobs: int,
    done: Callable[[int, ExperimentRun | GridOptimum], None],
) -> None:
    """Run ``tasks`` on ``jobs`` workers, calling ``done(index, result)`` as each finishes.

    A KeyboardInterrupt (Ctrl-C, or raised by ``done``) cancels what has not started and is
    re-raised; the results already passed to ``done`` are kept by the caller.
    """
    if jobs <= 1 or len(tasks) <= 1:
        for i, task in enumerate(tasks):
            done(i, work(task))
        return
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)), initializer=_init_worker
    )
    try:
        futures = {pool.submit(work, task): i for i, task in enumerate(tasks)}
        for future in concurrent.futures.as_completed(futures):
            done(futures[future], future.result())
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def run_hypotheses(
    robot: LoadedRobot,
    design: HypothesisDesign | None = None,
    progress: ProgressCallback | None = None,
    jobs: int | None = None,
) -> HypothesisResults:
    """Run the design on ``robot`` (the paper uses LBBL). Ctrl-C stops it cleanly: the runs
    finished so far are returned with ``interrupted=True``.

    Args:
        robot: from :func:`ipmcfab.dynamics.load_robot`.
        design: what to run (default :class:`HypothesisDesign`).
        progress: called after every run.
        jobs: worker processes (default all cores); the results do not depend on it.
    """
    design = HypothesisDesign() if design is None else design
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise OptimizerError(f"jobs must be at least 1, got {jobs}", field="jobs")
    if len(robot.actuators) - 1 != len(design.initial_gaits_deg[0]):
        raise OptimizerError(
            f"robot {robot.name} has {len(robot.actuators) - 1} free phases, the initial gaits "
            f"have {len(design.initial_gaits_deg[0])}: give initial gaits of the right length",
            field="initial_gaits_deg",
        )
    design.check_grids(len(robot.actuators) - 1)
    start = time.perf_counter()
    cpu_start = _cpu_seconds()
    objective = model_objective(robot)
    optimum = grid_optimum(objective, design.grid_step_deg)
    best = optimum.speed_cm_min
    total = design.n_runs()
    report(progress, 0, total, "dense-grid optimum")
    work = functools.partial(_run_task, robot, design, best)
    finished: dict[tuple[int, int], ExperimentRun] = {}
    plant_best: list[GridOptimum] = []

    def done_in(phase: int) -> Callable[[int, ExperimentRun | GridOptimum], None]:
        def done(index: int, outcome: ExperimentRun | GridOptimum) -> None:
            if isinstance(outcome, GridOptimum):
                plant_best.append(outcome)
                return
            finished[(phase, index)] = outcome
            report(progress, len(finished), total, outcome.method)

        return done

    model_tasks: list[_Task] = [
        _ModelTask(method, snr, ic, seed)
        for snr in design.snrs
        for ic in range(len(design.initial_gaits_deg))
        for seed in range(design.seeds)
        for method in _MODEL_METHODS
    ]
    interrupted = False
    try:
        # Phase 1: the model runs, and the plant's optimum beside them.
        first = model_tasks + ([_PlantOptimumTask()] if design.plant else [])
        _execute(first, work, jobs, done_in(0))
        if design.plant:
            sims = {
                r.seed: r.result
                for r in finished.values()
                if r.method == BO_KNOWN and r.noise == "none" and r.initial == 0
            }
            plant_tasks: list[_Task] = [
                _PlantTask(method, seed, sims.get(seed))
                for seed in range(design.plant_seeds)
                for method in (BO_UNIFORM, BO_SIM_PRIOR)
            ]
            _execute(plant_tasks, work, jobs, done_in(1))
    except KeyboardInterrupt:
        interrupted = True
    runs = tuple(finished[key] for key in sorted(finished))
    return HypothesisResults(
        design=design,
        robot=robot.name,
        optimum=optimum,
        plant_optimum=plant_best[0] if plant_best else None,
        runs=runs,
        seconds=time.perf_counter() - start,
        interrupted=interrupted,
        notes=(),
        jobs=jobs,
        environment=environment(jobs),
        cpu_seconds=_cpu_seconds() - cpu_start,
    )


def _best(results: HypothesisResults, part: str) -> float:
    if part == "model":
        return results.optimum.speed_cm_min
    return np.nan if results.plant_optimum is None else results.plant_optimum.speed_cm_min


def _group(results: HypothesisResults, part: str, method: str, noise: str) -> list[ExperimentRun]:
    """The runs of one cell, in (initial gait, seed) order: the unit of pairing."""
    group = [r for r in results.runs if (r.part, r.method, r.noise) == (part, method, noise)]
    return sorted(group, key=lambda r: (r.initial, r.seed))


def _fractions(results: HypothesisResults, group: list[ExperimentRun]) -> FloatArray:
    """(n_runs, budget) recommended value / optimum after each evaluation."""
    best = _best(results, group[0].part)
    return np.array([r.result.score for r in group]) / best


def summarize(results: HypothesisResults) -> list[SummaryRow]:
    """One row per (part, method, noise): medians, quartiles and bootstrap intervals of
    evaluations to 90/95 %, and the fraction of runs reaching each level with its interval."""
    rows: list[SummaryRow] = []
    keys = list(dict.fromkeys((r.part, r.method, r.noise) for r in results.runs))
    for part, method, noise in keys:
        group = _group(results, part, method, noise)
        best = _best(results, part)
        budget = group[0].budget
        fractions = _fractions(results, group)
        # (n_runs,) first evaluation reaching each level, budget + 1 for a run that never does.
        hits = {level: first_hits(fractions, level) for level in LEVELS}
        stats = {}
        intervals = {}
        for level, h in hits.items():
            c = h.astype(float)
            stats[level] = (
                float(np.median(c)),
                tuple(float(q) for q in np.percentile(c, [25, 75])),
            )
            intervals[level] = (bootstrap_median(h, budget), bootstrap_fraction(h <= budget))
        rows.append(
            SummaryRow(
                part=part,
                method=method,
                noise=noise,
                n_runs=len(group),
                budget=budget,
                reached_90=int(np.sum(hits[0.90] <= budget)),
                reached_95=int(np.sum(hits[0.95] <= budget)),
                median_90=stats[0.90][0],
                iqr_90=(stats[0.90][1][0], stats[0.90][1][1]),
                median_95=stats[0.95][0],
                iqr_95=(stats[0.95][1][0], stats[0.95][1][1]),
                final_fraction_median=float(np.median([r.result.score[-1] / best for r in group])),
                median_90_ci=intervals[0.90][0],
                median_95_ci=intervals[0.95][0],
                reached_90_ci=intervals[0.90][1],
                reached_95_ci=intervals[0.95][1],
            )
        )
    return rows


def _paired(
    results: HypothesisResults, part: str, a: str, b: str, noise: str
) -> tuple[FloatArray, FloatArray] | None:
    """Fractions of A and B on the runs they share (same initial gait and seed), or None."""
    ga, gb = _group(results, part, a, noise), _group(results, part, b, noise)
    shared = {(r.initial, r.seed) for r in ga} & {(r.initial, r.seed) for r in gb}
    ga = [r for r in ga if (r.initial, r.seed) in shared]
    gb = [r for r in gb if (r.initial, r.seed) in shared]
    if not ga:
        return None
    return _fractions(results, ga), _fractions(results, gb)


def compare(
    results: HypothesisResults,
    part: str,
    a: str,
    b: str,
    noise: str,
    factor: float,
    strict: bool,
) -> Comparison | None:
    """A against B at one noise level: medians to 90 % and 95 %, and the area under the curve
    (:mod:`~ipmcfab.learning.experiment_stats`); None if either was not run."""
    pair = _paired(results, part, a, b, noise)
    if pair is None:
        return None
    fa, fb = pair
    criteria = tuple(compare_medians(fa, fb, level, factor, strict) for level in LEVELS)
    criteria += (compare_areas(fa, fb, factor),)
    outcome = combine_criteria([c.outcome for c in criteria])
    return Comparison(noise, a, b, criteria, outcome)


def _counts(interval: Interval, budget: int) -> str:
    """``point [low, high]`` of an interval of evaluation counts."""
    low, high = format_count(interval.low, budget), format_count(interval.high, budget)
    return f"{format_count(interval.point, budget)} [{low}, {high}]"


def _account(c: Comparison, names: tuple[str, str], budgets: tuple[int, int]) -> str:
    """One comparison in words: each criterion's A, B and the difference's interval."""
    parts = []
    for crit in c.criteria:
        d = crit.difference
        if crit.name.startswith("median"):
            a, b = _counts(crit.a, budgets[0]), _counts(crit.b, budgets[1])
            label = crit.name.replace("median evaluations to ", "to ")
        else:
            a = f"{crit.a.point:.3f} [{crit.a.low:.3f}, {crit.a.high:.3f}]"
            b = f"{crit.b.point:.3f} [{crit.b.low:.3f}, {crit.b.high:.3f}]"
            label = "area"
        parts.append(
            f"{label}: {names[0]} {a} vs {names[1]} {b}, difference {d.point:+.3g} "
            f"[{d.low:+.3g}, {d.high:+.3g}] ({crit.outcome})"
        )
    return f"{c.noise}: " + "; ".join(parts)


def verdicts(results: HypothesisResults) -> list[Verdict]:
    """H1 (each BO variant needs at most half of PG's evaluations, every noise level), H2a
    (known target fewer than best observed, every noise level) and H2b (sim-trained prior fewer
    than uniform, plant), each judged on the bootstrap intervals of the medians to 90 % and
    95 % and of the area under the convergence curve: "undecided" where an interval straddles
    the line or the criteria disagree."""
    noises = [_snr_label(s) for s in results.design.snrs]
    budget = {r.method: r.budget for r in results.runs}

    def across_noise(a: str, b: str, names: tuple[str, str], factor: float, strict: bool):  # type: ignore[no-untyped-def]
        comparisons, words = [], []
        for noise in noises:
            c = compare(results, "model", a, b, noise, factor, strict)
            if c is None:
                words.append(f"{noise}: not run")
                continue
            comparisons.append(c)
            words.append(_account(c, names, (budget[a], budget[b])))
        outcomes = [c.outcome for c in comparisons]
        outcome = combine_all(outcomes) if len(comparisons) == len(noises) else "undecided"
        return outcome, " | ".join(words), tuple(comparisons)

    out: list[Verdict] = []
    if any(r.part == "model" for r in results.runs):
        for bo in (BO_BEST, BO_KNOWN):
            outcome, detail, comps = across_noise(bo, PG, ("BO", "PG"), 0.5, False)
            statement = f"{bo} needs at most half the evaluations of PG"
            out.append(Verdict("H1", statement, outcome, detail, comps))
        outcome, detail, comps = across_noise(BO_KNOWN, BO_BEST, ("known", "best"), 1.0, True)
        statement = "the known-target PI needs fewer evaluations than T = best observed"
        out.append(Verdict("H2a", statement, outcome, detail, comps))
    c = compare(results, "plant", BO_SIM_PRIOR, BO_UNIFORM, "plant", 1.0, True)
    if c is not None:
        statement = "the sim-trained GP prior needs fewer evaluations than a uniform prior (plant)"
        detail = _account(c, ("sim prior", "uniform"), (budget[BO_SIM_PRIOR], budget[BO_UNIFORM]))
        out.append(Verdict("H2b", statement, c.outcome, detail, (c,)))
    return out
