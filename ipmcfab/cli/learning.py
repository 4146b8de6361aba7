"""`ipmcfab` commands: learning (``optimize``, ``experiment hypotheses``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer

from ipmcfab.cli.app import app, fail, print_json, progress_bar

__all__ = ["optimize", "hypotheses"]

experiment_app = typer.Typer(help="Re-run the paper's experiments.", no_args_is_help=True)
app.add_typer(experiment_app, name="experiment")


@app.command()
def optimize(
    robot: str = typer.Argument(..., help="Robot preset, robot TOML, or chain such as LBBL."),
    method: str = typer.Option("bo", help="bo | bo-residual | pg | random."),
    target: str | None = typer.Option(
        None,
        help="PI target: best | shrinking | known:F (F of best); default: the optimiser's own.",
    ),
    evaluations: int = typer.Option(
        40, "--evals", help="Number of evaluations (trials), at most 1000."
    ),
    noise_snr: str = typer.Option("inf", help="Model noise: inf | 100 | 10 (std = best / SNR)."),
    seed: int = typer.Option(0, help="Seed of the optimiser and the noise."),
    plant: bool = typer.Option(False, "--plant", help="Optimise the simulated robot (stiction)."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Path | None = typer.Option(None, help="Write a convergence plot (PNG)."),
    calibration: Path | None = typer.Option(
        None, "--calibration", help="Calibration of 'ipmcfab calibrate' to estimate the parts with."
    ),
) -> None:
    """Learn a gait: print the best phases (deg) and the speed (cm/min)."""
    from ipmcfab.dynamics import load_robot
    from ipmcfab.learning.optimize import check_options, optimize_gait, parse_snr, plot_run

    if plot is not None and plot.suffix.lower() != ".png":
        fail(f"--plot {plot}: the plot is a PNG; give a file name ending in .png")
    snr = parse_snr(noise_snr)
    check_options(method, target, evaluations, snr, plant)
    rob = load_robot(robot, calibration=calibration)
    from ipmcfab.learning.threads import one_blas_thread

    with one_blas_thread(), progress_bar("optimising", enabled=not json_out) as progress:
        try:
            result = optimize_gait(rob, method, target, evaluations, snr, seed, plant, progress)
        except KeyboardInterrupt:
            fail("interrupted: nothing was written")
            return
    if plot is not None:
        plot_run(result, plot)
    gait = dict(zip(result.actuators, np.round(result.best_phases_deg, 2).tolist(), strict=True))
    if json_out:
        print_json(
            {
                "robot": result.robot,
                "method": result.method,
                "target": result.target,
                "noise_snr": None if np.isinf(result.snr) else result.snr,
                "plant": result.plant,
                "seed": result.seed,
                "evaluations": len(result.run.observed),
                "best_phases_deg": gait,
                "best_speed_cm_min": result.best_speed_cm_min,
                "grid_optimum_cm_min": None
                if result.optimum is None
                else result.optimum.speed_cm_min,
                "observed_cm_min": result.run.observed.tolist(),
                "recommended_speed_cm_min": result.run.score.tolist(),
            }
        )
        return
    typer.echo(
        f"{result.robot}: {result.method}, target {result.target or 'default'}, "
        f"{len(result.run.observed)} evaluations"
        f"{' on the plant' if result.plant else ''}"
    )
    typer.echo("best gait (deg): " + ", ".join(f"{k} {v:g}" for k, v in gait.items()))
    typer.echo(f"speed: {result.best_speed_cm_min:.4f} cm/min (noise-free)")
    if result.optimum is not None:
        typer.echo(
            f"grid optimum: {result.optimum.speed_cm_min:.4f} cm/min "
            f"({100 * result.best_speed_cm_min / result.optimum.speed_cm_min:.1f} %)"
        )
    if plot is not None:
        typer.echo(f"plot: {plot}")


@experiment_app.command()
def hypotheses(
    robot: str = typer.Option("crawler-lbbl", help="Robot preset (the paper uses LBBL)."),
    seeds: int = typer.Option(10, help="Repeats per method, noise level and initial gait."),
    plant_seeds: int = typer.Option(30, help="Runs per method on the plant."),
    jobs: int | None = typer.Option(
        None, help="Worker processes (default: all cores); results do not depend on it."
    ),
    out: Path = typer.Option(Path("hypotheses"), "-o", "--out", help="Output folder."),
    plant: bool = typer.Option(True, help="Also run uniform vs sim-trained prior on the plant."),
    bo_evaluations: int = typer.Option(50, "--bo-evals", help="BO budget per run on the model."),
    pg_evaluations: int = typer.Option(200, "--pg-evals", help="Policy-gradient budget per run."),
    plant_evaluations: int = typer.Option(40, "--plant-evals", help="Budget per run on the plant."),
    grid_step_deg: float = typer.Option(
        15.0, "--grid-step", help="Dense-grid step of the model optimum (deg)."
    ),
    plant_grid_step_deg: float = typer.Option(
        30.0, "--plant-grid-step", help="Grid step of the plant optimum (deg)."
    ),
) -> None:
    """H1 (BO vs policy gradient) and H2 (known target, sim prior): table, JSON and figures."""
    from ipmcfab.dynamics import load_robot
    from ipmcfab.learning.experiment_report import summary_table, write_results
    from ipmcfab.learning.experiments import HypothesisDesign, run_hypotheses, summarize, verdicts

    design = HypothesisDesign(
        seeds=seeds,
        plant_seeds=plant_seeds,
        bo_evaluations=bo_evaluations,
        pg_evaluations=pg_evaluations,
        plant_evaluations=plant_evaluations,
        grid_step_deg=grid_step_deg,
        plant=plant,
        plant_grid_step_deg=plant_grid_step_deg,
    )
    from ipmcfab.io import check_output_folder

    rob = load_robot(robot)
    design.check_grids(len(rob.actuators) - 1)
    # Refuse a bad -o before the hours-long run, not after it.
    check_output_folder(
        out, ["hypotheses.md", "hypotheses.json", "fig6_convergence.png", "fig9_plant.png"]
    )
    from ipmcfab.learning.threads import one_blas_thread

    with one_blas_thread(), progress_bar("hypotheses") as progress:
        results = run_hypotheses(rob, design, progress, jobs=jobs)
    if not results.runs:
        fail("interrupted before the first run finished: nothing was written")
    summary, found = summarize(results), verdicts(results)
    write_results(results, out, summary, found)
    typer.echo(summary_table(summary))
    for v in found:
        typer.echo(f"{v.name}: {v.outcome} - {v.statement}")
    state = " (interrupted: partial)" if results.interrupted else ""
    typer.echo(
        f"wrote {out}/hypotheses.md, hypotheses.json, fig6_convergence.png"
        f"{', fig9_plant.png' if plant else ''} in {results.seconds:.0f} s on {results.jobs} "
        f"worker(s), {results.cpu_seconds:.0f} s of CPU{state}"
    )
    if results.interrupted:
        raise typer.Exit(130)  # the shell's status for Ctrl-C; the partial report is written
