"""`ipmcfab estimate`: actuator parameters from geometry, in a Table-1-like table."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from ipmcfab.cli.app import app, print_json

__all__ = ["estimate"]

#: The leg a lone actuator carries; ``ipmcfab.estimate.report.DEFAULT_LEG`` (kept here so the
#: command's help does not import the estimate package at start-up; a test checks they agree).
DEFAULT_LEG = "gripper"

#: ``ipmcfab.dynamics.CALIBRATED_ALPHA`` (N/C), printed beside the estimated alpha; kept here
#: because importing the dynamics package would double the command's start-up (a test checks
#: they agree).
DYNAMICS_ALPHA_N_PER_C = 8.3545025


@app.command()
def estimate(
    source: str = typer.Argument(
        ...,
        metavar="INPUT",
        help="Shape or robot preset name, a spec file (.toml), or a mesh with face groups.",
    ),
    set_: list[str] = typer.Option(
        [], "--set", help="Override a spec field: key=value (repeatable)."
    ),
    material: str | None = typer.Option(
        None, "--material", help="Material whose [electromechanical] constants to use."
    ),
    leg: str = typer.Option(
        DEFAULT_LEG,
        "--leg",
        help="Leg a lone linear actuator carries for m1, b and c ('none' for a bare body).",
    ),
    calibration: Path | None = typer.Option(
        None,
        "--calibration",
        help="Calibration file of 'ipmcfab calibrate': its fitted constants and covariance.",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Estimate R, C, tau, omega_c, m1, m2, b, c, k and alpha of a part or of a robot's parts.

    Each estimated row is followed by its 5-95 % band from the constants' uncertainty (the
    calibration's covariance with --calibration, else the material's documented ranges). For
    a robot, the measured Table 1 rows of the actuators it uses follow its estimates.
    """
    from ipmcfab.estimate.report import estimate_input
    from ipmcfab.estimate.table import format_parameter_table

    report = estimate_input(
        source, tuple(set_), material, None if leg.lower() == "none" else leg, calibration
    )
    has_alpha = any(r.alpha_n_per_c is not None for r in report.rows)
    grip = _grip(report)
    if as_json:
        print_json(
            {
                **report.as_dict(),
                "dynamics_alpha_n_per_c": DYNAMICS_ALPHA_N_PER_C,
                "grip": None if grip is None else grip.as_dict(),
            }
        )
        return
    typer.echo(format_parameter_table(report.rows))
    if report.calibration:
        typer.echo(report.calibration)
    if has_alpha:
        typer.echo(
            f"alpha beside the dynamics' {DYNAMICS_ALPHA_N_PER_C:.3g} N/C (fitted to the paper's "
            "2.9 cm/min with Table 1's parameters, ipmcfab.dynamics.CALIBRATED_ALPHA)"
        )
    if grip is not None:
        typer.echo(f"{grip.message} [with the estimated alpha, at 3 V and 0.05 Hz]")
        if grip.verdict != "crawls" and calibration is None:
            typer.echo(
                "the paper's LBBL robot crawls, so this alpha (the literature coupling) is too "
                "weak for it: fit the coupling with 'ipmcfab calibrate' and pass --calibration"
            )


def _grip(report: Any) -> Any:
    """The Coulomb balance of an estimated robot with its own estimated alpha (None for a
    part): whether it crawls at all, at the paper's drive (``ipmcfab.dynamics.grip``)."""
    if report.parameters is None or report.parts[0].alpha_n_per_c is None:
        return None
    from ipmcfab.dynamics.chain import chain_model
    from ipmcfab.dynamics.grip import grip_check

    return grip_check(chain_model(report.parameters, report.parts[0].alpha_n_per_c))
