"""Degradation: the fixed-gait wear curve, and three learners on the degrading plant.

Part ``curve``: the paper's LBBL gait run 40 times in a row on the nominal plant (no scatter,
no noise) of each preset (``paper``: wear fitted to 0.5 / 2.15 on run 40; ``previous``; ``harsh``)
and on the experiment's robot (robot seed 0, Table 1 scatter); prints the speeds and writes
``docs/images/degradation_curve.png``.

Part ``compare``: on the ``paper`` plant (stiction, fitted wear, Table 1 scatter, 0.05 cm/min
noise), for each seed one robot (scatter drawn from the seed, fresh actuators) faces each of

- **stationary BO**: the default optimiser over the three free phases, 3 V;
- **time-aware BO**: the same with the forgetting kernel (``timeaware.time_aware_kernel``,
  forgetting rate learned);
- **lifetime BO**: time-aware BO over the phases and the drive amplitude (1.5-3 V), told each
  trial's measured speed times the lifetime fraction of its amplitude
  (``timeaware.WearPrior.lifetime_fraction``: the mean health over the trials left if that
  amplitude were kept, from the wear law of similar actuators and the wear charge measured so
  far). It values distance over the campaign rather than speed now.

for 40 trials of 60 s (a fresh robot per method: same scatter, same noise stream). Scores per
run: the distance crawled over the 40 trials (sum of the noise-free speeds x 1 min, cm) and the
mean noise-free speed of the last 10 trials. Paired per seed against stationary BO: the mean
difference with a 95 % bootstrap interval, and the seeds won.

Run: ``.venv/bin/python benchmarks/timeaware.py [--parts curve,compare] [--seeds 30]
[--trials 40] [--jobs N] [--json out.json]`` (default jobs: all cores).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import time
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ipmcfab.dynamics import DEFAULT_DRIVE, Drive
from ipmcfab.dynamics.calibration import WEAR_TARGET_RATIO
from ipmcfab.dynamics.chain import model_for_robot
from ipmcfab.dynamics.plant import PlantOptions, RobotPlant, plant_preset
from ipmcfab.dynamics.refit import fixed_gait_speeds
from ipmcfab.learning.bayesopt import BayesianOptimizer, default_kernel
from ipmcfab.learning.experiment_stats import N_BOOTSTRAP
from ipmcfab.learning.timeaware import WearPrior, time_aware_kernel

METHODS = ("stationary BO", "time-aware BO", "lifetime BO")
#: assumption: the amplitude range of the lifetime learner: 1.5 V, half the paper's drive,
#: still moves every actuator; 3 V is the paper's drive and the other learners' fixed value.
AMPLITUDE_RANGE_V = (1.5, 3.0)
IMAGE = Path(__file__).resolve().parents[1] / "docs" / "images" / "degradation_curve.png"


def curve(trials: int) -> dict[str, list[float]]:
    model = model_for_robot("LBBL")
    out = {}
    for preset in ("paper", "previous", "harsh"):
        options = plant_preset(preset, scatter_frac=0.0, speed_noise_cm_min=0.0)
        out[f"nominal plant, {preset}"] = fixed_gait_speeds(RobotPlant(model, options), trials)
    robot0 = RobotPlant(model, PlantOptions(speed_noise_cm_min=0.0), seed=0)
    out["robot seed 0 (Table 1 scatter), paper"] = fixed_gait_speeds(robot0, trials)
    return out


def plot_curve(curves: dict[str, list[float]], path: Path) -> None:
    fig = Figure(figsize=(7, 4))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for (name, speeds), style in zip(curves.items(), ("-o", "--", ":", "-."), strict=True):
        s = np.array(speeds)
        ax.plot(np.arange(1, len(s) + 1), s / s[0], style, ms=3, label=name)
    ax.axhline(0.25, color="grey", lw=0.8)
    ax.axhline(WEAR_TARGET_RATIO, color="r", lw=0.8, ls="--", label="target 0.5 / 2.15 on run 40")
    ax.axvline(8, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("run of the paper's LBBL gait (60 s, 3 V)")
    ax.set_ylabel("speed / first run's speed")
    ax.set_ylim(-0.1, 1.15)
    ax.legend(fontsize=8)
    ax.set_title("Degradation of a fixed gait", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def run_one(seed: int, method: str, n_trials: int) -> dict[str, object]:
    """One learner on one fresh robot; every number derives from ``seed`` and ``method``."""
    from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

    threadpool_limits(limits=1)
    options = PlantOptions()
    plant = RobotPlant(model_for_robot("LBBL"), options, seed=seed)
    lifetime = method == "lifetime BO"
    periodic = [True, True, True] + ([False] if lifetime else [])
    bounds = [(0.0, 360.0)] * 3 + ([AMPLITUDE_RANGE_V] if lifetime else [])
    kernel = None if method == "stationary BO" else time_aware_kernel(default_kernel(periodic))
    optimizer = BayesianOptimizer(bounds, periodic, seed=seed, kernel=kernel)
    prior = WearPrior.from_options(options)
    measured, true, amplitudes, told = [], [], [], []
    wear_refs: list[float] = []
    n_b = plant.nominal_model.n_bodies
    for trial in range(n_trials):
        x = optimizer.ask()
        amplitude = float(x[3]) if lifetime else DEFAULT_DRIVE.amplitude_v
        assert isinstance(amplitude, float)
        drive = Drive(amplitude_v=amplitude)
        wear_before = float(np.mean(plant.charge_passed_c[:n_b]))
        y = plant.run(np.concatenate([[0.0], x[:3]]), drive)
        assert plant.last_run is not None
        measured.append(y)
        true.append(float(plant.last_run.speed_cm_min))
        amplitudes.append(amplitude)
        if lifetime:
            # The drive's current is logged: this trial's wear, scaled back to the reference.
            wear = float(np.mean(plant.charge_passed_c[:n_b])) - wear_before
            wear_refs.append(wear / prior.wear_per_trial(amplitude, 1.0))
            fraction = prior.lifetime_fraction(
                wear_before, amplitude, float(np.mean(wear_refs)), n_trials - trial
            )
            y = y * fraction
        told.append(y)
        optimizer.tell(x, y)
    return {
        "seed": seed,
        "method": method,
        "measured": measured,
        "true": true,
        "amplitude_v": amplitudes,
        "told": told,
    }


def _bootstrap_mean(values: np.ndarray) -> tuple[float, float]:
    rng = np.random.default_rng(0)
    idx = rng.integers(0, len(values), size=(N_BOOTSTRAP, len(values)))
    means = values[idx].mean(axis=1)
    return float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def compare(seeds: int, trials: int, jobs: int) -> dict[str, list[dict[str, object]]]:
    tasks = [(seed, method) for seed in range(seeds) for method in METHODS]
    results: dict[tuple[int, str], dict[str, object]] = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_one, s, m, trials): (s, m) for s, m in tasks}
        for future in concurrent.futures.as_completed(futures):
            results[futures[future]] = future.result()
            print(f"  done seed {futures[future][0]} {futures[future][1]}", flush=True)
    return {m: [results[(s, m)] for s in range(seeds)] for m in METHODS}


def report(runs: dict[str, list[dict[str, object]]], last: int) -> None:
    def score(name: str) -> tuple[np.ndarray, np.ndarray]:
        true = np.array([r["true"] for r in runs[name]], dtype=float)
        return true.sum(axis=1), true[:, -last:].mean(axis=1)

    n = len(runs[METHODS[0]])
    print(f"\n{n} robots (seeds), {len(runs[METHODS[0]][0]['true'])} trials each")  # type: ignore[arg-type]
    print(
        f"| method | distance over the campaign, cm: mean [95 % CI] | last {last}, cm/min: mean "
        "[95 % CI] | distance - stationary: mean [95 % CI] | robots better | mean amplitude, V |"
    )
    print("|---|---|---|---|---:|---:|")
    base_d, _ = score(METHODS[0])
    for name in METHODS:
        d, s = score(name)
        lo, hi = _bootstrap_mean(d)
        slo, shi = _bootstrap_mean(s)
        diff = d - base_d
        if name == METHODS[0]:
            paired = "-"
            wins = "-"
        else:
            dlo, dhi = _bootstrap_mean(diff)
            paired = f"{diff.mean():+.2f} [{dlo:+.2f}, {dhi:+.2f}]"
            wins = f"{int(np.sum(diff > 0))}/{n}"
        amp = np.mean([np.mean(r["amplitude_v"]) for r in runs[name]])  # type: ignore[call-overload]
        print(
            f"| {name} | {d.mean():.2f} [{lo:.2f}, {hi:.2f}] | {s.mean():.3f} [{slo:.3f}, "
            f"{shi:.3f}] | {paired} | {wins} | {amp:.2f} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", default="curve,compare")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--last", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)))
    parser.add_argument("--json", default=None, help="also write the raw results here")
    args = parser.parse_args()
    parts = args.parts.split(",")
    out: dict[str, object] = {}
    if "curve" in parts:
        curves = curve(args.trials)
        out["curve"] = curves
        print("Fixed gait (paper LBBL), speed (cm/min) on runs 1, 5, 8, 10, 20, 30, 40:")
        for name, s in curves.items():
            picks = [s[i - 1] for i in (1, 5, 8, 10, 20, 30, 40) if i <= len(s)]
            ratio8 = s[7] / s[0] if len(s) >= 8 else float("nan")
            print(
                f"  {name}: {', '.join(f'{v:.3f}' for v in picks)}; run 8 / run 1 = "
                f"{ratio8:.3f}; last / first = {s[-1] / s[0]:.3f}"
            )
        plot_curve(curves, IMAGE)
        print(f"wrote {IMAGE}")
    if "compare" in parts:
        start = time.perf_counter()
        runs = compare(args.seeds, args.trials, args.jobs)
        report(runs, args.last)
        print(f"wall time {time.perf_counter() - start:.0f} s on {args.jobs} workers")
        out["compare"] = runs
    if args.json:
        Path(args.json).write_text(json.dumps(out), encoding="utf-8")


if __name__ == "__main__":
    main()
