"""--calibration on simulate, optimize and build, the speed band, and the grip's verdict."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ipmcfab.cli import app
from ipmcfab.dynamics.calibration import PAPER_SPEED_CM_MIN

runner = CliRunner()


def _run(*args: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, list(args))


def test_simulate_with_a_calibration_estimates_the_parts(calibration_file: Path) -> None:
    r = _run("simulate", "crawler-lbbl", "--phases", "0,0,270,90", "--calibration",
             str(calibration_file), "--json")  # fmt: skip
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["parameters"] == "estimate"
    assert data["calibration"].startswith("calibrated: 5 records of carrico2019-table1")
    # alpha is the estimate's own, from the calibrated coupling, not the 8.35 of Table 1's C
    assert 6.0 < data["alpha_n_per_c"] < 8.3
    # the calibration fitted LBBL's speed
    assert abs(data["speed_cm_min"] - PAPER_SPEED_CM_MIN) < 0.01
    assert data["grip"]["verdict"] == "crawls"


def test_simulate_band_and_grip_lines(calibration_file: Path) -> None:
    r = _run("simulate", "crawler-lbbl", "--phases", "0,0,270,90", "--calibration",
             str(calibration_file), "--band")  # fmt: skip
    assert r.exit_code == 0, r.stderr
    lines = r.stdout.splitlines()
    band = next(line for line in lines if line.startswith("  5-95 %:"))
    low, high = (float(x) for x in band.split()[2].split("-"))
    assert low < PAPER_SPEED_CM_MIN < 1.02 * high
    assert lines[-1].startswith("grip: crawls:")


def test_simulate_says_a_weak_drive_will_stall() -> None:
    r = _run("simulate", "LBBL", "--phases", "0,0,270,90", "--amplitude-v", "0.05")
    assert r.exit_code == 0, r.stderr
    assert r.stdout.splitlines()[-1].startswith("grip: it will stall: the bodies' force")
    assert "cannot stall or slip: see grip" in r.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "LBBL", "--phases", "0,0,270,90"],
        ["optimize", "LBBL", "--evals", "3"],
        ["build", "--quiet"],
    ],
)
def test_a_missing_or_foreign_calibration_is_one_line_exit_2(
    args: list[str], tmp_path: Path
) -> None:
    for bad in (tmp_path / "nope.toml", Path(__file__).parents[2] / "pyproject.toml"):
        extra = ["-o", str(tmp_path / "out")] if args[0] == "build" else []
        r = _run(*args, *extra, "--calibration", str(bad))
        assert r.exit_code == 2
        assert r.stderr.count("\n") == 1 and r.stderr.startswith("error: ")
        assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_simulate_band_needs_estimated_parameters() -> None:
    r = _run("simulate", "LBBL", "--phases", "0,0,270,90", "--band")
    assert r.exit_code == 2
    assert "--calibration" in r.stderr and r.stderr.count("\n") == 1


def test_estimate_says_the_literature_coupling_stalls_the_robot(calibration_file: Path) -> None:
    r = _run("estimate", "crawler-lbbl")
    assert r.exit_code == 0, r.stderr
    *_, verdict, hint = r.stdout.splitlines()
    assert verdict.startswith("grip: it will stall:")
    assert "literature coupling" in hint and "--calibration" in hint  # the paper's robot crawls
    r = _run("estimate", "crawler-lbbl", "--calibration", str(calibration_file))
    assert "literature coupling" not in r.stdout
    r = _run("estimate", "crawler-lbbl", "--calibration", str(calibration_file), "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["grip"]["verdict"] == "crawls"
    part = _run("estimate", "linear-actuator", "--json")
    assert json.loads(part.stdout)["grip"] is None  # a part alone has no chain to check


def test_optimize_takes_the_calibration(calibration_file: Path) -> None:
    r = _run("optimize", "crawler-lbbl", "--method", "random", "--evals", "4", "--json",
             "--calibration", str(calibration_file))  # fmt: skip
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["evaluations"] == 4


@pytest.mark.slow
def test_build_records_the_calibration(calibration_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = _run("build", "-o", str(out), "--quiet", "--evaluations", "4",
             "--calibration", str(calibration_file))  # fmt: skip
    assert r.exit_code == 0, r.stderr
    summary = json.loads((out / "build.json").read_text())
    digest = hashlib.sha256(calibration_file.read_bytes()).hexdigest()
    assert summary["calibration"]["sha256"] == digest
    assert summary["calibration"]["path"] == str(calibration_file)
    assert summary["calibration"]["provenance"].startswith("calibrated: ")
    assert summary["robot"]["gait"]["parameters"] == "estimate"
    report = (out / "report.md").read_text()
    assert digest[:16] in report and "each band from its covariance" in report
    written = json.loads((out / "robot/parameters.json").read_text())
    first = written["rows"][0]
    assert first["source"] == "estimate (xr-resin, calibrated)"
    lo, hi = first["band"]["resistance_ohm"]
    assert f"| {lo:.0f}-{hi:.0f} |" in report
