"""Benchmark: ipmcfab's Bayesian optimiser, its variants, BoTorch, scikit-optimize,
bayesian-optimization and random search, on the same gait objectives; the model prior on the
plant with a wrong model; the default against random search on test functions; ask() timing.

Parts (``--parts``, default all):

- ``lbbl``, ``lblbl``: the noise-free simulated speed of the crawler's free phases (0-360 deg,
  body 1 fixed at 0 deg), seeds 0..9, budget 30. Score: evaluations until the best
  observation reaches 95 % of the dense-grid optimum (noise-free, so the best observation is
  the honest recommendation for every library). Peers: BoTorch ``SingleTaskGP`` + ``LogEI``
  (its defaults: standardised outcome, inputs normalised to the unit cube, ``optimize_acqf``
  with 10 restarts from 512 raw samples; d + 1 Sobol points first), scikit-optimize
  ``gp_minimize`` (gp_hedge, 10 random points) and bayesian-optimization (UCB, 5 random
  points), each with its defaults and without periodicity (none of them has it).
- ``plant``: the simulated LBBL robot (``RobotPlant``: stiction, the plant's default actuator
  scatter (Table 1's spread), measurement noise; degradation off, ``--degradation`` turns it
  on), the first 6 robot seeds whose fresh grid optimum is at least 1 cm/min (``--robots``,
  ``--min-plant-speed``; ``--robot-seeds`` names them instead), optimiser seeds 0..9, budget
  20. The prior is the dynamics model with every body's alpha divided by 10 (the geometry's
  alpha is about 10x below the calibrated one). Score: evaluations until the recommendation
  (observed gait with the best posterior mean) reaches 95 % of the fresh plant's grid optimum,
  its noise-free speed. Each row per robot, then pooled over the robots.
- ``suite``: the default against random search (median best after 30 evaluations, 10
  seeds) on periodic and non-periodic test functions, d = 1 to 6.
- ``timing``: ``ask()`` with 100 observations of a periodic 4-D function.

Run: ``.venv/bin/python benchmarks/learning.py [--parts lbbl,plant] [--seeds 10]``. The peers
are imported here only, and only if installed (``pip install -e '.[bench]'``; BoTorch needs
a CPU torch: ``pip install torch==2.13.0 botorch``).
"""

from __future__ import annotations

import os

# One BLAS thread for every library: GP matrices are small, and on a shared 2-core machine a
# threaded BLAS mostly waits for its own threads. Set before numpy loads BLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import functools  # noqa: E402
import importlib.util  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from scipy.stats import qmc  # noqa: E402

from ipmcfab.dynamics import load_robot  # noqa: E402
from ipmcfab.dynamics.plant import PlantOptions, RobotPlant  # noqa: E402
from ipmcfab.learning import (  # noqa: E402
    BayesianOptimizer,
    BestObserved,
    RandomSearch,
    ShrinkingTarget,
)
from ipmcfab.learning.kernels import SquaredExponential  # noqa: E402
from ipmcfab.learning.model_prior import (  # noqa: E402
    MODEL_PRIOR_RESIDUAL_VARIANCE,
    PRIOR_SCATTER_FRAC,
    ModelSource,
    model_prior,
    prior_means,
)
from ipmcfab.learning.objective import GaitObjective, full_phases, grid_optimum  # noqa: E402
from ipmcfab.learning.robots import model_objective  # noqa: E402
from ipmcfab.learning.testfunctions import TEST_FUNCTIONS, best_after  # noqa: E402

FloatArray = np.ndarray


class _Reached(Exception):
    """Raised inside a peer's objective once the level is reached (stops its loop early)."""


class _Objective:
    """Counts calls, keeps the values and the objective's own time; stops at the level."""

    def __init__(self, objective: GaitObjective, level: float, budget: int) -> None:
        self.objective = objective
        self.level = level
        self.budget = budget
        self.seconds = 0.0
        self.values: list[float] = []

    def __call__(self, x: FloatArray) -> float:
        if len(self.values) >= self.budget or (self.values and max(self.values) >= self.level):
            raise _Reached
        start = time.perf_counter()
        value = float(self.objective.true_speed(np.asarray(x, dtype=float)[None, :])[0])
        self.seconds += time.perf_counter() - start
        self.values.append(value)
        return value

    @property
    def first_reach(self) -> int | None:
        hits = np.flatnonzero(np.maximum.accumulate(self.values) >= self.level)
        return int(hits[0]) + 1 if hits.size else None


def _ask_tell(make: Callable[[int, int], Any]) -> Callable[[_Objective, int], None]:
    def run(f: _Objective, seed: int) -> None:
        opt = make(f.objective.n_free, seed)
        try:
            while True:
                x = opt.ask()
                opt.tell(x, f(x))
        except _Reached:
            pass

    return run


def _ipmcfab(**kw: Any) -> Callable[[_Objective, int], None]:
    return _ask_tell(lambda d, s: BayesianOptimizer([(0.0, 360.0)] * d, [True] * d, seed=s, **kw))


def _ml_kernel(d: int) -> SquaredExponential:
    """The kernel before this benchmark's priors: ML-II length scales within 0.03-5."""
    return SquaredExponential(
        [0.2] * d,
        1.0,
        [1.0] * d,
        length_scale_bounds=(0.03, 5.0),
        signal_variance_bounds=(0.01, 100),
    )


def run_botorch(f: _Objective, seed: int) -> None:
    import torch
    from botorch.acquisition import LogExpectedImprovement
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms import Normalize, Standardize
    from botorch.optim import optimize_acqf
    from gpytorch.mlls import ExactMarginalLogLikelihood

    torch.manual_seed(seed)
    d = f.objective.n_free
    unit = torch.stack([torch.zeros(d), torch.ones(d)]).double()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # d + 1 is not a power of 2; the design is still fine
        design = qmc.Sobol(d, scramble=True, seed=seed).random(d + 1)
    X = torch.tensor(design, dtype=torch.double)
    try:
        Y = torch.tensor([[f(360.0 * x.numpy())] for x in X], dtype=torch.double)
        while True:
            model = SingleTaskGP(
                X, Y, input_transform=Normalize(d=d), outcome_transform=Standardize(m=1)
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
                acq = LogExpectedImprovement(model, best_f=Y.max())
                x, _ = optimize_acqf(acq, bounds=unit, q=1, num_restarts=10, raw_samples=512)
            y = f(360.0 * x[0].numpy())
            X = torch.cat([X, x])
            Y = torch.cat([Y, torch.tensor([[y]], dtype=torch.double)])
    except _Reached:
        pass


def run_skopt(f: _Objective, seed: int) -> None:
    from skopt import gp_minimize

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            gp_minimize(
                lambda x: -f(np.array(x)),
                [(0.0, 360.0)] * f.objective.n_free,
                n_calls=f.budget + 1,
                random_state=seed,
            )
        except _Reached:
            pass


def run_bayes_opt(f: _Objective, seed: int) -> None:
    from bayes_opt import BayesianOptimization

    names = [f"p{i}" for i in range(f.objective.n_free)]
    opt = BayesianOptimization(
        f=lambda **kw: f(np.array([kw[n] for n in names])),
        pbounds={n: (0.0, 360.0) for n in names},
        random_state=seed,
        verbose=0,
        allow_duplicate_points=True,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            opt.maximize(init_points=5, n_iter=f.budget)
        except _Reached:
            pass


def _run_random(f: _Objective, seed: int) -> None:
    _ask_tell(lambda d, s: RandomSearch([(0.0, 360.0)] * d, [True] * d, seed=s))(f, seed)


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def contenders(target: float) -> dict[str, Callable[[_Objective, int], None]]:
    """Every row of the gait table: ipmcfab's default, its variants, the peers, random."""
    rows: dict[str, Callable[[_Objective, int], None]] = {
        "ipmcfab default": _ipmcfab(),
        "  without the trigonometric mean": _ipmcfab(harmonic=False),
        "  EI instead of log-EI": _ipmcfab(acquisition="ei"),
        "  UCB instead of log-EI": _ipmcfab(acquisition="ucb"),
        "  d + 1 Sobol points instead of 2": _ask_tell(
            lambda d, s: BayesianOptimizer([(0.0, 360.0)] * d, [True] * d, seed=s, n_initial=d + 1)
        ),
        "  ML length scales (no prior)": _ask_tell(
            lambda d, s: BayesianOptimizer(
                [(0.0, 360.0)] * d, [True] * d, seed=s, kernel=_ml_kernel(d)
            )
        ),
        "  PI, T = best observed (paper)": _ipmcfab(target=BestObserved()),
        "  PI, T = shrinking": _ipmcfab(target=ShrinkingTarget()),
        "  PI, T = 95 % known (paper)": _ipmcfab(target=target),
        "ipmcfab before (PI T=best, ML, 2 pts)": _ask_tell(
            lambda d, s: BayesianOptimizer(
                [(0.0, 360.0)] * d,
                [True] * d,
                seed=s,
                target=BestObserved(),
                kernel=_ml_kernel(d),
                n_initial=2,
                harmonic=False,
            )
        ),
    }
    if _installed("botorch"):
        rows["BoTorch SingleTaskGP + LogEI"] = run_botorch
    if _installed("skopt"):
        rows["scikit-optimize gp_minimize"] = run_skopt
    if _installed("bayes_opt"):
        rows["bayesian-optimization"] = run_bayes_opt
    rows["random search"] = _run_random
    return rows


def _summary(reach: list[int | None], budget: int) -> tuple[str, str, int]:
    censored = [budget + 1 if r is None else r for r in reach]
    med = float(np.median(censored))
    q1, q3 = np.percentile(censored, [25, 75])
    fmt = lambda v: f">{budget}" if v > budget else f"{v:g}"  # noqa: E731
    return fmt(med), f"[{fmt(q1)}, {fmt(q3)}]", sum(r is not None for r in reach)


def gait_table(robot: str, seeds: int, budget: int) -> None:
    objective = model_objective(load_robot(robot))
    start = time.perf_counter()
    optimum = grid_optimum(objective)
    level = 0.95 * optimum.speed_cm_min
    print(
        f"\n## {robot}: dense-grid optimum {optimum.speed_cm_min:.4f} cm/min at "
        f"{np.round(optimum.phases_deg, 1).tolist()} deg ({time.perf_counter() - start:.0f} s); "
        f"95 % level {level:.4f}; {seeds} seeds, budget {budget}\n"
    )
    print("| optimiser | evals to 95 %: median | IQR | reached | s/suggestion |")
    print("|---|---:|---|---:|---:|")
    for name, run in contenders(level).items():
        reach, per = [], []
        for seed in range(seeds):
            f = _Objective(objective, level, budget)
            t0 = time.perf_counter()
            run(f, seed)
            per.append((time.perf_counter() - t0 - f.seconds) / max(1, len(f.values)))
            reach.append(f.first_reach)
        med, iqr, n = _summary(reach, budget)
        print(
            f"| {name.strip()} | {med} | {iqr} | {n}/{seeds} | {np.median(per):.3f} |", flush=True
        )


def _prior_optimum_score(prior: Callable[[FloatArray], FloatArray], score: Callable) -> float:
    """The plant's speed at the first trial with this prior (the prior mean's maximiser)."""
    first = BayesianOptimizer([(0.0, 360.0)] * 3, [True] * 3, prior_mean=prior).ask()
    return float(score(first[None])[0])


#: The plant part's robot rule (``--robots``, ``--min-plant-speed``). assumption: a robot whose
#: fresh grid optimum is below 1 cm/min (a third of the model's 3.02) does not crawl in any
#: useful sense, and its 95 % level sits in the measurement noise (0.05 cm/min); with Table 1's
#: spread, seeds 1, 2 and 6 of the first 9 are such robots (best gaits 0.003, -0.051, -0.032).
#: The first 6 that crawl are used (0, 3, 4, 5, 7, 8).
PLANT_ROBOTS = 6
MIN_PLANT_SPEED_CM_MIN = 1.0


def _plant_options(degradation: bool, band_factor: float) -> PlantOptions:
    defaults = PlantOptions()
    return PlantOptions(
        degradation=degradation, stiction_band_frac=defaults.stiction_band_frac * band_factor
    )


def plant_optimum(robot_seed: int, options: PlantOptions) -> Any:
    """The fresh plant's grid optimum (30 deg grid, refined twice), noise-free."""
    fresh = RobotPlant(load_robot("LBBL").model, options, seed=robot_seed)
    objective = GaitObjective(lambda P: np.array([fresh.expected_speed(p) for p in P]), 3)
    return grid_optimum(objective, step_deg=30.0, refine=2)


def choose_robots(
    n: int, min_speed: float, options: PlantOptions, max_seed: int = 100
) -> tuple[list[tuple[int, Any]], list[tuple[int, float]]]:
    """The first ``n`` robot seeds (0, 1, ...) whose fresh grid optimum is at least
    ``min_speed`` cm/min, with their optima, and the seeds skipped on the way (with theirs)."""
    chosen: list[tuple[int, Any]] = []
    skipped: list[tuple[int, float]] = []
    for seed in range(max_seed):
        if len(chosen) == n:
            break
        optimum = plant_optimum(seed, options)
        if optimum.speed_cm_min >= min_speed:
            chosen.append((seed, optimum))
        else:
            skipped.append((seed, optimum.speed_cm_min))
    return chosen, skipped


def _spread_name(spread: float | None) -> str:
    return "Table 1's spread" if spread is None else f"a {spread:.0%} band"


@functools.cache
def _prior_sources() -> dict[str, ModelSource]:
    """The priors' sources, made once so that ``model_prior``'s cache serves every robot. They
    know only the nominal model (alpha / 10 but for one) and the plant's default bands."""
    model = load_robot("LBBL").model
    wrong_model = model.with_alpha(model.alpha_n_per_c / 10.0)
    band = PlantOptions().stiction_band_frac
    return {
        "nominal": ModelSource(wrong_model, stiction_band_frac=band, scatter_frac=0.0),
        "table1": ModelSource(wrong_model, stiction_band_frac=band, scatter_frac=None),
        "band10": ModelSource(wrong_model, stiction_band_frac=band, scatter_frac=0.1),
        "half band": ModelSource(wrong_model, stiction_band_frac=band / 2, scatter_frac=0.0),
        "right alpha": ModelSource(model, stiction_band_frac=band, scatter_frac=PRIOR_SCATTER_FRAC),
    }


def plant_table(
    seeds: int,
    budget: int,
    options: PlantOptions,
    robot_seed: int = 0,
    only: tuple[str, ...] = (),
    optimum: Any = None,
) -> dict[str, list[int | None]]:
    """One robot's table; returns each row's evaluations to 95 % (None: not reached)."""
    robot = load_robot("LBBL")
    fresh = RobotPlant(robot.model, options, seed=robot_seed)

    # The drive is the plant's default in every call: the paper's 3 V, 0.05 Hz, 60 s trials.
    def score(X: FloatArray) -> FloatArray:
        return np.array([fresh.expected_speed(p) for p in full_phases(X)])

    start = time.perf_counter()
    if optimum is None:
        optimum = plant_optimum(robot_seed, options)
    level = 0.95 * optimum.speed_cm_min
    right = model_objective(robot).true_speed
    wrong_model = robot.model.with_alpha(robot.model.alpha_n_per_c / 10.0)
    wrong = model_objective(dataclasses.replace(robot, model=wrong_model)).true_speed
    print(
        f"\n## Plant (LBBL, robot seed {robot_seed}, stiction band "
        f"{options.stiction_band_frac:g}, scatter "
        f"{'Table 1' if options.scatter_frac is None else f'{options.scatter_frac:g}'}, noise "
        f"{options.speed_noise_cm_min:g} cm/min, degradation "
        f"{'on' if options.degradation else 'off'}): "
        f"fresh grid optimum {optimum.speed_cm_min:.4f} cm/min at "
        f"{np.round(optimum.phases_deg, 1).tolist()} deg "
        f"({time.perf_counter() - start:.0f} s); {seeds} optimiser seeds, budget {budget}\n"
    )
    sources = _prior_sources()
    default_key = "table1" if PRIOR_SCATTER_FRAC is None else "band10"

    def prior(key: str) -> Callable[[], Any]:
        def build() -> Any:
            t0, c0 = time.perf_counter(), time.process_time()
            mean = model_prior(sources[key]).mean
            first = _prior_optimum_score(mean, score)
            print(
                f"- prior '{key}': built in {time.perf_counter() - t0:.1f} s wall, "
                f"{time.process_time() - c0:.1f} s CPU ({sources[key].n_gaits} simulated gaits,"
                f" cached per source); its first trial scores "
                f"{first:.3f} cm/min on the plant ({first / optimum.speed_cm_min:.0%})",
                flush=True,
            )
            return mean

        return build

    def family() -> Any:
        return prior_means(dataclasses.replace(sources[default_key], band_factors=(1.0, 0.5, 1.5)))

    rv = MODEL_PRIOR_RESIDUAL_VARIANCE
    mark = {k: " (default)" if k == default_key else "" for k in ("table1", "band10")}
    rows: dict[str, dict[str, Any]] = {
        "uniform prior (default bo)": {},
        "plain residual, viscous model, alpha / 10 (paper Alg. 2)": {
            "prior_mean": lambda: wrong,
            "prior_scale": "fixed",
        },
        "learned a m + b, viscous model, alpha / 10 (before)": {"prior_mean": lambda: wrong},
        "learned a m + b, viscous model, right alpha": {"prior_mean": lambda: right},
        "model with stiction, nominal parameters, alpha / 10": {"prior_mean": prior("nominal")},
        "  the same with half the stiction band": {"prior_mean": prior("half band")},
        f"model with stiction over Table 1's spread, alpha / 10, 0.5{mark['table1']}": {
            "prior_mean": prior("table1"),
            "residual_variance": rv,
        },
        f"model with stiction over a 10 % band, alpha / 10, 0.5{mark['band10']}": {
            "prior_mean": prior("band10"),
            "residual_variance": rv,
        },
        "model with stiction, nominal parameters, alpha / 10, 0.5": {
            "prior_mean": prior("nominal"),
            "residual_variance": rv,
        },
        "  Table 1's spread at 0.1 (the optimiser's default)": {"prior_mean": prior("table1")},
        "  a 10 % band at 0.1 (the optimiser's default)": {"prior_mean": prior("band10")},
        "  the default's spread, 0.5, right alpha": {
            "prior_mean": prior("right alpha"),
            "residual_variance": rv,
        },
        "  the default's spread, 0.5, family of bands x1, x0.5, x1.5 (MAP choice)": {
            "prior_mean": family,
            "residual_variance": rv,
        },
    }
    print("\n| prior | evals to 95 %: median | IQR | reached | s/ask (CPU) |")
    print("|---|---:|---|---:|---:|")
    results: dict[str, list[int | None]] = {}
    for name, lazy in rows.items():
        if only and not any(part in name for part in only):
            continue
        kw = dict(lazy)
        if "prior_mean" in kw:
            kw["prior_mean"] = kw["prior_mean"]()
        reach: list[int | None] = []
        cpu: list[float] = []
        for seed in range(seeds):
            plant = RobotPlant(robot.model, options, seed=robot_seed)  # the same robot, fresh
            opt = BayesianOptimizer([(0.0, 360.0)] * 3, [True] * 3, seed=seed, **kw)
            hit = None
            for i in range(budget):  # the runner's scoring, stopped once the level is reached
                c0 = time.process_time()
                x = opt.ask()
                cpu.append(time.process_time() - c0)
                opt.tell(x, plant.run(full_phases(x[None])[0]))
                if float(score(opt.recommend()[None])[0]) >= level:
                    hit = i + 1
                    break
            reach.append(hit)
        results[name.strip()] = reach
        med, iqr, n = _summary(reach, budget)
        print(
            f"| {name.strip()} | {med} | {iqr} | {n}/{seeds} | {np.median(cpu):.3f} |", flush=True
        )
    return results


def pooled_table(per_robot: dict[int, dict[str, list[int | None]]], budget: int) -> None:
    """Each row's figures per robot and pooled over the robots' runs."""
    robots = list(per_robot)
    names = [n for n in next(iter(per_robot.values())) if all(n in r for r in per_robot.values())]
    print(f"\n## Plant, robots {robots}: median evaluations to 95 %, reached (pooled last)\n")
    print(
        "| prior | "
        + " | ".join(f"robot {r}" for r in robots)
        + " | pooled: median | IQR | reached |"
    )
    print("|---|" + "---|" * len(robots) + "---:|---|---:|")
    for name in names:
        cells = []
        for r in robots:
            med, _, n = _summary(per_robot[r][name], budget)
            cells.append(f"{med}, {n}/{len(per_robot[r][name])}")
        pooled = [x for r in robots for x in per_robot[r][name]]
        med, iqr, n = _summary(pooled, budget)
        print(f"| {name} | " + " | ".join(cells) + f" | {med} | {iqr} | {n}/{len(pooled)} |")


def suite_table(seeds: int, budget: int) -> None:
    print(f"\n## Default against random search: median best after {budget} evaluations\n")
    print("normalised: (best - median of f) / (max of f - median of f) over the box\n")
    print("| function | d | periodic | ipmcfab default | random search | default >= random |")
    print("|---|---:|---|---:|---:|---|")
    for fn in TEST_FUNCTIONS:
        best = {
            "bo": np.median(
                [
                    best_after(BayesianOptimizer(fn.bounds, fn.periodic, seed=s), fn, budget)
                    for s in range(seeds)
                ]
            ),
            "random": np.median(
                [
                    best_after(RandomSearch(fn.bounds, fn.periodic, seed=s), fn, budget)
                    for s in range(seeds)
                ]
            ),
        }
        norm = {k: fn.normalised(v) for k, v in best.items()}
        verdict = "yes" if best["bo"] >= best["random"] else "NO"
        print(
            f"| {fn.name} | {fn.dim} | {'yes' if fn.periodic[0] else 'no'} | {norm['bo']:.3f} | "
            f"{norm['random']:.3f} | {verdict} |",
            flush=True,
        )


def time_ask(n: int = 100, d: int = 4, repeats: int = 5) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds of ``ask()`` with ``n`` observations of a periodic 4-D function.

    The CPU time of this (single-threaded) process is what the wall time would be on an idle
    core; on a shared machine the wall time also counts the waits for a core.
    """
    rng = np.random.default_rng(0)
    wall, cpu = [], []
    for r in range(repeats):
        X = rng.uniform(0, 360, (n, d))
        y = np.cos(np.radians(X - 40.0)).sum(axis=1) + 0.05 * rng.normal(size=n)
        opt = BayesianOptimizer([(0, 360)] * d, [True] * d, seed=r)
        opt.tell_many(X, y)
        start, start_cpu = time.perf_counter(), time.process_time()
        opt.ask()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", default="lbbl,lblbl,plant,suite,timing")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--evals", type=int, default=30, help="budget of the gait tables")
    parser.add_argument("--plant-evals", type=int, default=20)
    parser.add_argument("--degradation", action="store_true", help="the plant wears (part plant)")
    parser.add_argument(
        "--plant-band",
        type=float,
        default=1.0,
        help="the plant's stiction band as a factor of its default (the priors keep the default)",
    )
    parser.add_argument(
        "--plant-rows", default="", help="comma-separated parts of the plant rows' names to run"
    )
    parser.add_argument(
        "--robot-seeds",
        default="",
        help="comma-separated robots (scatter draws) of part plant; default: the rule below",
    )
    parser.add_argument(
        "--robots",
        type=int,
        default=PLANT_ROBOTS,
        help="part plant: the first N robot seeds whose fresh optimum is --min-plant-speed",
    )
    parser.add_argument(
        "--min-plant-speed",
        type=float,
        default=MIN_PLANT_SPEED_CM_MIN,
        help="part plant: a robot is used if its fresh grid optimum is at least this (cm/min)",
    )
    args = parser.parse_args()
    parts = {p.strip() for p in args.parts.split(",")}
    peers = ("botorch", "skopt", "bayes_opt")
    print("peers installed: " + ", ".join(f"{m} {_installed(m)}" for m in peers))
    if "lbbl" in parts:
        gait_table("LBBL", args.seeds, args.evals)
    if "lblbl" in parts:
        gait_table("LBLBL", args.seeds, args.evals)
    if "plant" in parts:
        options = _plant_options(args.degradation, args.plant_band)
        if args.robot_seeds:
            chosen = [(int(r), None) for r in args.robot_seeds.split(",")]
        else:
            t0 = time.perf_counter()
            chosen, skipped = choose_robots(args.robots, args.min_plant_speed, options)
            print(
                f"\nplant robots: the first {args.robots} robot seeds whose fresh grid optimum is "
                f">= {args.min_plant_speed:g} cm/min: {[s for s, _ in chosen]} "
                f"({', '.join(f'{s}: {o.speed_cm_min:.3f}' for s, o in chosen)} cm/min); "
                f"skipped {len(skipped)} that do not crawl: "
                f"{', '.join(f'{s} ({v:.3f})' for s, v in skipped) or 'none'} "
                f"({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
        only = tuple(r for r in args.plant_rows.split(",") if r)
        per_robot = {
            seed: plant_table(args.seeds, args.plant_evals, options, seed, only, optimum)
            for seed, optimum in chosen
        }
        if len(per_robot) > 1:
            pooled_table(per_robot, args.plant_evals)
    if "suite" in parts:
        suite_table(args.seeds, 30)
    if "timing" in parts:
        wall, cpu = time_ask()
        print(
            f"\nask() with 100 observations in 4 periodic dimensions, {len(wall)} repeats: "
            f"CPU median {np.median(cpu):.3f} s (max {max(cpu):.3f}), wall median "
            f"{np.median(wall):.3f} s (load average {os.getloadavg()[0]:.1f} on "
            f"{os.cpu_count()} cores); target < 0.1 s: "
            f"{'met' if np.median(cpu) < 0.1 else 'NOT met'} (CPU)"
        )


if __name__ == "__main__":
    main()
