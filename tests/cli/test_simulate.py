"""`ipmcfab simulate`: speeds, JSON, the Fig. 8 plot, and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ipmcfab.cli import app

runner = CliRunner()


def test_paper_gait_prints_paper_speed() -> None:
    result = runner.invoke(app, ["simulate", "crawler-lbbl", "--phases", "0,0,270,90"])
    assert result.exit_code == 0, result.stderr
    assert "speed: 2.900 cm/min (fast simulator)" in result.stdout
    assert "body 1 0, body 2 0, leg 1 270, leg 2 90" in result.stdout


@pytest.mark.parametrize(
    ("robot", "table2"), [("crawler-lbbl", "0,0,270,90"), ("LBLBL", "0,30,270,0,110")]
)
def test_without_phases_the_paper_gait_runs(robot: str, table2: str) -> None:
    bare = runner.invoke(app, ["simulate", robot, "--json"])
    given = runner.invoke(app, ["simulate", robot, "--phases", table2, "--json"])
    assert bare.exit_code == 0, bare.stderr
    assert json.loads(bare.stdout) == json.loads(given.stdout)


def test_without_phases_a_chain_the_paper_never_ran_is_refused() -> None:
    result = runner.invoke(app, ["simulate", "LBLBBL"])
    assert result.exit_code == 2
    assert "--phases is needed" in result.stderr and result.stderr.count("\n") == 1


def test_json_and_options() -> None:
    result = runner.invoke(
        app,
        ["simulate", "LBLBL", "--phases", "0,30,270,0,110", "--duration-s", "30",
         "--amplitude-v", "2", "--frequency-hz", "0.1", "--json"],
    )  # fmt: skip
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["chain"] == "LBLBL" and data["duration_s"] == 30.0
    assert data["amplitude_v"] == 2.0 and data["frequency_hz"] == 0.1
    assert list(data["phases_deg"]) == ["body 1", "body 2", "leg 1", "leg 2", "leg 3"]
    assert isinstance(data["speed_cm_min"], float)


def test_plot_is_written(tmp_path: Path) -> None:
    out = tmp_path / "fig8.png"
    result = runner.invoke(app, ["simulate", "LBBL", "--phases", "0,0,270,90", "--plot", str(out)])
    assert result.exit_code == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "speed: 2.900 cm/min" in result.stdout


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["LXBL", "--phases", "0,0,0"], "unknown module letter"),
        (["LLBL", "--phases", "0,0,0,0"], "adjacent"),
        (["LBBL", "--phases", "0,0,270"], "needs 4 phases"),
        (["LBBL", "--phases", "0,x,270,90"], "comma-separated numbers"),
        (["LBBL", "--phases", "0,0,270,90", "--amplitude-v", "-3"], "--amplitude-v must be > 0"),
        (["LBBL", "--phases", "0,0,270,90", "--duration-s", "0"], "--duration-s"),
        (["LBBL", "--phases", "0,0,270,90", "--frequency-hz", "0"], "--frequency-hz"),
        (["LBBL", "--phases", "0,0,270,90", "--amplitude-v", "3,3"], "--amplitude-v"),
        # Once printed "speed: inf".
        (["LBBL", "--phases", "0,0,270,90", "--amplitude-v", "1e308"], "at most 10 V"),
        # Once ran unbounded (Radau over 1000 periods).
        (
            ["LBBL", "--phases", "0,0,270,90", "--method", "reference", "--duration-s", "20000"],
            "--duration-s must be > 0 and at most 3600",
        ),
        (
            ["LBBL", "--phases", "0,0,270,90", "--method", "reference", "--duration-s", "600"],
            "reference simulator",
        ),
        # Once a traceback (a file name too long for the file system).
        (["L" + "B" * 300 + "L", "--phases", "0"], "at most 24"),
        (["LBBL", "--phases", "0,0,270,90", "--method", "euler"], "--method"),
        (["gripper", "--phases", "0"], "not a robot spec"),
        (["LBBL", "--phases", "0,0,270,90", "--plot", "out.jpg"], "PNG"),
        # Once ran out of memory (tens of GB of time samples) with a traceback.
        (["LBBL", "--phases", "0,0,270,90", "--duration-s", "1e9"], "at most 3600 s"),
        (["LBBL", "--phases", "0,0,270,90", "--frequency-hz", "1e6"], "at most 10 Hz"),
        (["LBBL", "--phases", "0,0,270,90", "--frequency-hz", "10", "--duration-s", "3600"], "GiB"),
        (["LBBL", "--phases", "0,0,270,90", "--plot", "/proc/ipmcfab-x.png"], "cannot write"),
    ],
)
def test_bad_input_is_one_line_exit_2(args: list[str], fragment: str) -> None:
    result = runner.invoke(app, ["simulate", *args])
    assert result.exit_code == 2
    assert fragment in result.stderr
    assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr


def test_invalid_robot_spec_is_refused(tmp_path: Path) -> None:
    spec = tmp_path / "robot.toml"
    spec.write_text('kind = "robot"\nname = "r"\nchain = "LBBL"\nmodule_gap_mm = -1\n')
    result = runner.invoke(app, ["simulate", str(spec), "--phases", "0,0,270,90"])
    assert result.exit_code == 2
    assert "module_gap_mm" in result.stderr and result.stderr.count("\n") == 1
