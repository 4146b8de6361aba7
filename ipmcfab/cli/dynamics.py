"""`ipmcfab simulate` and `ipmcfab identify step|frequency`: the dynamics commands."""

from __future__ import annotations

import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import typer

from ipmcfab.cli.app import app, print_json
from ipmcfab.errors import SpecError

__all__ = [
    "simulate",
    "identify_app",
    "identify_step_command",
    "identify_frequency_command",
    "drive_from_options",
]


def _numbers(text: str, option: str) -> list[float]:
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise SpecError(
            f"{option} {text!r}: give comma-separated numbers, e.g. {option} 0,0,270,90"
        ) from None


def drive_from_options(
    amplitude_v: float | list[float] | None,
    frequency_hz: float | None,
    duration_s: float | None,
    duration_flag: str = "--duration-s",
) -> Any:
    """The validated ``Drive`` of the options given; the library's defaults for the others.

    ``duration_flag`` is the option that gave the run length (``campaign new`` calls it
    ``--trial-s``), named in its error.
    """
    from ipmcfab.dynamics import Drive

    given: dict[str, object] = {
        name: tuple(value) if isinstance(value, list) else value
        for name, value in (
            ("amplitude_v", amplitude_v),
            ("frequency_hz", frequency_hz),
            ("duration_s", duration_s),
        )
        if value is not None
    }
    try:
        return Drive(**given)  # type: ignore[arg-type]
    except SpecError as exc:
        if exc.field != "duration_s":
            raise
        raise SpecError(str(exc).replace("duration_s", duration_flag)) from None


def _paper_gait(chain: str) -> list[float]:
    """The paper's optimised gait of ``chain`` (Table 2), the default of ``simulate``."""
    from ipmcfab.dynamics import PAPER_LBBL_PHASES_DEG, PAPER_LBLBL_PHASES_DEG

    gaits = {"LBBL": PAPER_LBBL_PHASES_DEG, "LBLBL": PAPER_LBLBL_PHASES_DEG}
    if chain not in gaits:
        raise SpecError(
            f"--phases is needed for a {chain} robot: the paper's Table 2 gives gaits for LBBL "
            "and LBLBL only"
        )
    return list(gaits[chain])


@app.command()
def simulate(
    robot: str = typer.Argument(
        ..., metavar="ROBOT", help="Robot spec file, robot preset name, or a chain such as LBBL."
    ),
    phases_deg: str | None = typer.Option(
        None,
        "--phases",
        help="Phase of each actuator (deg): bodies rear->front, then legs; default the paper's "
        "Table 2 gait (LBBL, LBLBL).",
    ),
    duration_s: float | None = typer.Option(
        None, "--duration-s", help="Run length (s); default 60, at most 3600."
    ),
    amplitude_v: str | None = typer.Option(
        None,
        "--amplitude-v",
        help="Drive amplitude (V): one value or one per actuator; default 3, at most 10.",
    ),
    frequency_hz: float | None = typer.Option(
        None, "--frequency-hz", help="Drive frequency (Hz); default 0.05, within 0.001-10."
    ),
    method: str = typer.Option(
        "fast", "--method", help="fast (reduced model) or reference (Radau on Eq. 6)."
    ),
    plot: Path | None = typer.Option(
        None, "--plot", help="Write rear/central/front positions over time to this PNG."
    ),
    calibration: Path | None = typer.Option(
        None,
        "--calibration",
        help="Calibration file of 'ipmcfab calibrate': estimate the robot's parts with it "
        "(alpha from its coupling).",
    ),
    band: bool = typer.Option(
        False,
        "--band",
        help="Also the 5-95 % speed band from the constants' uncertainty (estimated robots).",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Simulate a gait from rest and print the crawling speed (cm/min).

    A last line says whether the design crawls at all on a real tube: the Coulomb balance of
    its legs' grip, weight and the bodies' force (it will slip, it will stall, or it crawls).
    """
    from ipmcfab.dynamics import load_robot, simulate_speeds
    from ipmcfab.dynamics import simulate as run_simulation
    from ipmcfab.dynamics.grip import grip_check
    from ipmcfab.dynamics.plot import plot_trajectory

    if method not in ("fast", "reference"):
        raise SpecError(f"--method must be 'fast' or 'reference', got {method!r}")
    loaded = load_robot(robot, calibration=calibration)
    model = loaded.model
    if phases_deg is None:
        phase_list = _paper_gait(model.chain)
    else:
        phase_list = _numbers(phases_deg, "--phases")
    amplitudes = None if amplitude_v is None else _numbers(amplitude_v, "--amplitude-v")
    drive = drive_from_options(
        amplitudes[0] if amplitudes is not None and len(amplitudes) == 1 else amplitudes,
        frequency_hz,
        duration_s,
    )
    speed_band = None
    if band:
        from ipmcfab.dynamics.speed_band import speed_band as run_band

        speed_band = run_band(loaded, phase_list, drive)
    if plot is not None or method == "reference":
        trajectory = run_simulation(model, phase_list, drive, method=method)  # type: ignore[arg-type]
        speed = trajectory.speed_cm_min
        if plot is not None:
            plot_trajectory(trajectory, plot, title=f"{loaded.name}: {speed:.3f} cm/min")
    else:
        speed = float(simulate_speeds(model, [phase_list], drive)[0])
    grip = grip_check(model, drive)
    _report_simulation(loaded, drive, phase_list, method, speed, plot, as_json, grip, speed_band)


def _report_simulation(
    loaded: Any,
    drive: Any,
    phase_list: list[float],
    method: str,
    speed: float,
    plot: Path | None,
    as_json: bool,
    grip: Any,
    speed_band: Any,
) -> None:
    """Print what ``simulate`` ran, the speed (and its band), and the grip's verdict."""
    from ipmcfab.dynamics.chain import actuator_names

    model = loaded.model
    amplitude = drive.amplitude_v
    names = actuator_names(model)
    if as_json:
        print_json(
            {
                "robot": loaded.name,
                "chain": model.chain,
                "parameters": loaded.parameters,
                "alpha_n_per_c": float(model.alpha_n_per_c[0]),
                "phases_deg": dict(zip(names, phase_list, strict=True)),
                "amplitude_v": list(amplitude) if isinstance(amplitude, tuple) else amplitude,
                "frequency_hz": drive.frequency_hz,
                "duration_s": drive.duration_s,
                "method": method,
                "speed_cm_min": speed,
                "speed_band": None if speed_band is None else speed_band.as_dict(),
                "calibration": loaded.calibration,
                "grip": grip.as_dict(),
                "plot": str(plot) if plot is not None else None,
            }
        )
        return
    gait = ", ".join(f"{n} {p:g}" for n, p in zip(names, phase_list, strict=True))
    amp_text = f"{amplitude:g} V" if isinstance(amplitude, float) else f"{list(amplitude)} V"
    calibrated = ", calibrated" if loaded.calibration else ""
    typer.echo(
        f"robot {loaded.name} ({model.chain}, {loaded.parameters} parameters{calibrated}, "
        f"alpha {model.alpha_n_per_c[0]:.4g} N/C)"
    )
    if loaded.calibration:
        typer.echo(loaded.calibration)
    typer.echo(
        f"gait (deg): {gait}; {amp_text} at {drive.frequency_hz:g} Hz for {drive.duration_s:g} s"
    )
    viscous = (
        "" if grip.verdict == "crawls" else "; the viscous chain cannot stall or slip: see grip"
    )
    typer.echo(f"speed: {speed:.3f} cm/min ({method} simulator{viscous})")
    if speed_band is not None:
        typer.echo(
            f"  5-95 %: {speed_band.low:.3f}-{speed_band.high:.3f} cm/min (median "
            f"{speed_band.median:.3f}; {speed_band.n_draws} draws of the constants, fast "
            f"simulator; the Coulomb balance crawls in "
            f"{100 * speed_band.crawl_fraction:.0f} % of them)"
        )
    typer.echo(grip.message)
    if plot is not None:
        typer.echo(f"plot: {plot}")


identify_app = typer.Typer(
    help="Fit actuator parameters to measurements (step or frequency response).",
    no_args_is_help=True,
)
app.add_typer(identify_app, name="identify")


def _pm(value: float, error: float, scale: float, unit: str, digits: int = 4) -> str:
    return f"{value * scale:#.{digits}g} +/- {error * scale:.2g} {unit}"


@identify_app.command("step")
def identify_step_command(
    data: Path = typer.Argument(..., metavar="DATA.csv", help="CSV with a header row."),
    series_resistance_ohm: float = typer.Option(..., "--re-ohm", help="Series resistor R_e (ohm)."),
    step_v: float = typer.Option(1.0, "--step-v", help="Height of the voltage step (V)."),
    time_column: str = typer.Option("time_s", "--time-column", help="Time column (s)."),
    voltage_column: str = typer.Option(
        "voltage_v", "--voltage-column", help="Column of the voltage across R_e (V)."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Fit R and C to a step response (paper Eqs 7-8); reports (R + R_e) C and RC.

    DATA.csv holds the voltage across the series resistor R_e after a step of --step-v volts,
    t = 0 at the step (earlier samples are ignored).
    """
    from ipmcfab.dynamics.identification import identify_step
    from ipmcfab.tables import read_columns

    columns = read_columns(data, [time_column, voltage_column])
    fit = identify_step(
        columns[time_column], columns[voltage_column], series_resistance_ohm, step_v
    )
    if as_json:
        print_json({"data": str(data), **asdict(fit)})
        return
    typer.echo(
        f"step response {data}: {fit.n_points} samples, R_e {series_resistance_ohm:g} ohm, "
        f"step {step_v:g} V"
    )
    typer.echo(f"  R          {_pm(fit.resistance_ohm, fit.resistance_se_ohm, 1, 'ohm')}")
    typer.echo(f"  C          {_pm(fit.capacitance_f, fit.capacitance_se_f, 1e3, 'mF')}")
    typer.echo(
        f"  (R+R_e) C  {_pm(fit.circuit_time_constant_s, fit.circuit_time_constant_se_s, 1, 's')}"
        "   circuit time constant (tau of Eq. 7)"
    )
    typer.echo(
        f"  R C        {_pm(fit.actuator_time_constant_s, fit.actuator_time_constant_se_s, 1, 's')}"
        "   actuator's own time constant (tau of Table 1)"
    )
    typer.echo(f"  v_e(0)     {fit.amplitude_v:.4g} V   R^2 {fit.r_squared:.4f}")


@identify_app.command("frequency")
def identify_frequency_command(
    data: Path = typer.Argument(..., metavar="DATA.csv", help="CSV with a header row."),
    stiffness_n_per_cm: float = typer.Option(
        ..., "--stiffness-n-per-cm", help="Stiffness from a static load test (N/cm)."
    ),
    input_kind: str = typer.Option(
        "force", "--input", help="force (magnitude in m/N) or voltage (m/V, needs --rc-s)."
    ),
    rc_s: float | None = typer.Option(None, "--rc-s", help="Actuator RC (s), voltage input."),
    frequency_column: str = typer.Option(
        "frequency_hz", "--frequency-column", help="Frequency column (Hz)."
    ),
    magnitude_column: str | None = typer.Option(
        None,
        "--magnitude-column",
        help="Magnitude column (default magnitude_m_per_n, or magnitude_m_per_v for voltage).",
    ),
    phase_column: str = typer.Option(
        "phase_deg", "--phase-column", help="Phase column (deg), used when present."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Fit effective mass and damping to a frequency response, stiffness given (Fig 5b2).

    DATA.csv holds the magnitude of displacement per force (m/N) or per voltage (m/V) and,
    optionally, the phase (deg) at each frequency (Hz).
    """
    from ipmcfab.dynamics.identification import MAX_STIFFNESS_N_PER_M, identify_frequency
    from ipmcfab.tables import read_columns

    max_n_per_cm = MAX_STIFFNESS_N_PER_M / 100.0

    if input_kind not in ("force", "voltage"):
        raise SpecError(f"--input must be 'force' or 'voltage', got {input_kind!r}")
    if input_kind == "voltage" and rc_s is None:
        raise SpecError("--input voltage: give the actuator's RC with --rc-s (from identify step)")
    magnitude = magnitude_column or (
        "magnitude_m_per_n" if input_kind == "force" else "magnitude_m_per_v"
    )
    # The library takes SI; the option is in the N/cm of Table 1 and is checked here, in its
    # own unit: 1e308 N/cm would overflow to inf N/m on the way.
    if not (math.isfinite(stiffness_n_per_cm) and 0 < stiffness_n_per_cm <= max_n_per_cm):
        raise SpecError(
            f"--stiffness-n-per-cm must be > 0 and at most {max_n_per_cm:g} N/cm "
            f"(Table 1's actuators are near 1 N/cm), got {stiffness_n_per_cm:g}"
        )
    columns = read_columns(data, [frequency_column, magnitude], optional=(phase_column,))
    fit = identify_frequency(
        columns[frequency_column],
        columns[magnitude],
        stiffness_n_per_cm * 100.0,
        columns.get(phase_column),
        input_kind,  # type: ignore[arg-type]
        rc_s,
    )
    if as_json:
        print_json({"data": str(data), **asdict(fit)})
        return
    phase_note = "magnitude and phase" if fit.used_phase else "magnitude only"
    typer.echo(
        f"frequency response {data}: {fit.n_points} points, {phase_note}, {input_kind} input"
    )
    typer.echo(f"  m     {_pm(fit.mass_kg, fit.mass_se_kg, 1e3, 'g')}")
    typer.echo(f"  b     {_pm(fit.damping_n_s_per_m, fit.damping_se_n_s_per_m, 1e3, 'dyn s/cm')}")
    typer.echo(f"  k     {fit.stiffness_n_per_m / 100:.4g} N/cm (given)")
    typer.echo(
        f"  f_n   {fit.natural_frequency_hz:.4g} Hz   zeta {fit.damping_ratio:.3g}   "
        f"rms log-magnitude residual {fit.rms_log_residual:.2g}"
    )
    if fit.gain_n_per_v is not None and fit.gain_se_n_per_v is not None:
        typer.echo(f"  alpha C  {_pm(fit.gain_n_per_v, fit.gain_se_n_per_v, 1, 'N/V')}")
