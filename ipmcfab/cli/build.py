"""`ipmcfab build`: from a robot (or part) spec to a folder with everything a lab needs."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

from ipmcfab.cli.app import app
from ipmcfab.errors import OptimizerError
from ipmcfab.progress import ProgressCallback

if TYPE_CHECKING:
    from ipmcfab.workflow import BuildResult

__all__ = ["build_command", "summary_lines", "DEFAULT_EVALUATIONS"]

#: ``ipmcfab.workflow.DEFAULT_EVALUATIONS``, repeated so that ``--help`` need not import every
#: stage (tests/cli/test_build.py checks that the two agree).
DEFAULT_EVALUATIONS = 60


@contextlib.contextmanager
def _stage_bars(enabled: bool) -> Iterator[ProgressCallback]:
    """One rich bar per stage on stderr; a stage's bar stays, completed, when the next starts."""
    if not enabled:
        yield lambda done, total, label: None
        return
    columns = (
        TextColumn("{task.description:<42}"),
        BarColumn(bar_width=30),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
    )
    tasks: dict[str, TaskID] = {}
    # Started at the first stage, so an input rejected before any work prints only its error.
    bars = Progress(*columns, console=Console(stderr=True))

    def update(done: int, total: int, label: str) -> None:
        stage = label.split(":", 1)[0]
        if not tasks:
            bars.start()
        if stage not in tasks:
            for task in tasks.values():
                bars.update(task, completed=bars.tasks[task].total or 1)
                bars.stop_task(task)
            tasks[stage] = bars.add_task(stage, total=max(total, 1))
        bars.update(tasks[stage], completed=done, total=max(total, 1))

    try:
        yield update
        for task in tasks.values():
            bars.update(task, completed=bars.tasks[task].total or 1)
    finally:
        if tasks:
            bars.stop()


def summary_lines(result: BuildResult, seconds: float) -> list[str]:
    """The few lines printed after a build: what was built, how long it all takes, where."""
    from ipmcfab.workflow.summary import hours_text

    out, t = result.out_dir, result.timeline
    pieces = sum(p.copies for p in result.parts)
    what = f"robot {result.robot.chain}" if result.robot else "part"
    lines = [
        f"built {result.name} ({what}) into {out}/ in {seconds:.1f} s: {len(result.files)} files",
        f"  print      {pieces} piece{'s' if pieces > 1 else ''}, "
        f"{hours_text(t.stage_min('print'))} "
        + "("
        + ", ".join(f"{p.copies} x {p.name}" for p in result.parts)
        + ")",
        f"  wet work   {hours_text(t.total_min - t.stage_min('print'))} "
        "(hydrolysis, plating, segmentation)",
        f"  total      {hours_text(t.total_min)} from first print to plated {result.kind}, "
        f"{hours_text(t.hands_on_min)} hands-on",
    ]
    if result.robot is not None:
        g = result.robot.gait
        gait = ", ".join(f"{n} {p:.0f}" for n, p in zip(g.actuators, g.phases_deg, strict=True))
        paper = (
            f"; paper's gait {g.paper_speed_cm_min:.2f}" if g.paper_speed_cm_min is not None else ""
        )
        lines.append(
            f"  gait       {gait} deg: {g.speed_cm_min:.2f} cm/min on the model "
            f"({g.evaluations} BO evaluations{paper})"
        )
    folders: dict[str, list[str]] = {}
    for name in result.files:
        head, _, tail = name.rpartition("/")
        folders.setdefault(head, []).append(tail)
    for head, names in folders.items():
        lines.append(f"  {(head + '/') if head else './':<24} {', '.join(names)}")
    lines.append(f"report: {out / 'index.html'} (open in a browser) and {out / 'report.md'}")
    return lines


@app.command("build")
def build_command(
    source: str | None = typer.Argument(
        None,
        metavar="INPUT",
        help="Robot or shape preset, spec file (.toml) or mesh; default the paper's LBBL robot.",
        show_default=False,
    ),
    out_dir: Path = typer.Option(Path("build"), "-o", "--out", help="Folder to build into."),
    seed: int = typer.Option(0, "--seed", help="Seed of the gait optimisation."),
    evaluations: int = typer.Option(
        DEFAULT_EVALUATIONS, "--evaluations", help="Model evaluations of the gait optimisation."
    ),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bars."),
    calibration: Path | None = typer.Option(
        None, "--calibration", help="Calibration of 'ipmcfab calibrate' for the robot's estimate."
    ),
    mask_material: str | None = typer.Option(
        None,
        "--mask-material",
        help="Print the electrode gaps in this mask material as tool T1 (e.g. fep-mask); the "
        "protocol then cuts none of them. See docs/masking.md.",
    ),
    mask_mode: str | None = typer.Option(
        None,
        "--mask-mode",
        help="With --mask-material: 'through-wall' (an insulating strip, the default) or 'skin'.",
    ),
) -> None:
    """Build every part's files, G-code and protocol, the robot's gait, and a report."""
    from ipmcfab.workflow import build

    if evaluations < 1:
        raise OptimizerError(f"--evaluations must be >= 1, got {evaluations}")
    start = time.perf_counter()
    with _stage_bars(not quiet) as progress:
        result = build(
            source,
            out_dir,
            seed,
            progress,
            evaluations=evaluations,
            calibration=calibration,
            mask_material=mask_material,
            mask_mode=mask_mode,
        )
    for line in summary_lines(result, time.perf_counter() - start):
        typer.echo(line)
