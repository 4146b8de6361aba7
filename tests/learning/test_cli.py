"""``ipmcfab optimize`` and ``ipmcfab experiment hypotheses`` through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ipmcfab.cli import app


def _run(*args: str) -> object:
    return CliRunner().invoke(app, list(args))


def test_optimize_json_reports_gait_and_speed() -> None:
    r = _run("optimize", "crawler-lbbl", "--method", "random", "--evals", "5", "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert list(data["best_phases_deg"]) == ["body 1", "body 2", "leg 1", "leg 2"]
    assert data["best_phases_deg"]["body 1"] == 0.0
    assert len(data["observed_cm_min"]) == 5
    assert data["best_speed_cm_min"] == max(data["recommended_speed_cm_min"][-1:])


def test_optimize_text_and_plot(tmp_path: Path) -> None:
    plot = tmp_path / "run.png"
    r = _run("optimize", "LBBL", "--method", "pg", "--evals", "8", "--plot", str(plot))
    assert r.exit_code == 0, r.stderr
    assert "best gait (deg): body 1 0" in r.stdout and "cm/min" in r.stdout
    assert plot.stat().st_size > 5_000


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--method", "genetic"], "--method 'genetic' is unknown"),
        (["--evals", "1000000000"], "--evals must be within 1-1000"),
        (["--target", "known:2"], "--target"),
        (["--noise-snr", "-3"], "--noise-snr"),
        (["--plant", "--noise-snr", "10"], "own noise"),
        (["--plot", "out.txt"], ".png"),
        (["--evals", "0"], "--evals"),
        (["--evals", "2", "--seed", "-1"], "--seed"),
        (["--evals", "2", "--method", "random", "--plot", "/proc/ipmcfab-x.png"], "cannot write"),
    ],
)
def test_optimize_bad_input_is_one_line_exit_2(args: list[str], message: str) -> None:
    r = _run("optimize", "LBBL", *args)
    assert r.exit_code == 2
    assert message in r.stderr
    assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1
    assert "Traceback" not in r.stderr


def test_optimize_unknown_robot() -> None:
    r = _run("optimize", "crawler-xyz")
    assert r.exit_code == 2 and "crawler-xyz" in r.stderr


@pytest.mark.slow
def test_experiment_hypotheses_writes_table_json_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "hyp"
    r = _run(
        "experiment",
        "hypotheses",
        "--seeds",
        "1",
        "--plant-seeds",
        "2",
        "-o",
        str(out),
        "--bo-evals",
        "3",
        "--pg-evals",
        "8",
        "--plant-evals",
        "3",
        "--grid-step",
        "60",
        "--plant-grid-step",
        "120",
    )
    assert r.exit_code == 0, r.stderr
    assert "H1" in r.stdout and "H2a" in r.stdout and "H2b" in r.stdout
    md = (out / "hypotheses.md").read_text()
    assert "| model | PG | none |" in md
    assert json.loads((out / "hypotheses.json").read_text())["design"]["seeds"] == 1
    assert (out / "fig6_convergence.png").exists() and (out / "fig9_plant.png").exists()


def test_experiment_bad_input(tmp_path: Path) -> None:
    r = _run("experiment", "hypotheses", "--seeds", "0", "-o", str(tmp_path / "x"))
    assert r.exit_code == 2 and "seeds" in r.stderr
    assert not (tmp_path / "x").exists()
    # An existing file as -o was once replaced by the results folder.
    a_file = tmp_path / "mine.stl"
    a_file.write_text("solid")
    r = _run("experiment", "hypotheses", "--seeds", "1", "-o", str(a_file))
    assert r.exit_code == 2 and "is a file" in r.stderr and r.stderr.count("\n") == 1
    assert a_file.read_text() == "solid"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        # Once asked for 339 TiB of grid.
        (["--grid-step", "0.01"], "--grid-step 0.01 gives a grid of"),
        # 1.7 million gaits: hours of simulation.
        (["--grid-step", "3"], "--grid-step 3 gives a grid of 1.73e+06 gaits"),
        (["--plant-grid-step", "5"], "--plant-grid-step 5 gives a grid"),
        (["--bo-evals", "100000"], "--bo-evals must be within 1-1000"),
        (["--jobs", "0"], "--jobs must be at least 1"),
        (["--plant-seeds", "0"], "--plant-seeds must be within 1-100"),
    ],
)
def test_experiment_work_is_capped_before_it_starts(
    tmp_path: Path, args: list[str], message: str
) -> None:
    r = _run("experiment", "hypotheses", "-o", str(tmp_path / "x"), *args)
    assert r.exit_code == 2
    assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1
    assert message in r.stderr
    assert not (tmp_path / "x").exists()
