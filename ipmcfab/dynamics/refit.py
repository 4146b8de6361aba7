"""Refit every calibrated plant constant from its stated target, after the model changed.

Three constants are fitted, each to one number of the paper (``calibration.py`` gives the
sources), in this order because each depends on the ones before it:

1. ``CALIBRATED_ALPHA`` (N/C): the model's LBBL speed with the paper gait is 2.9 cm/min.
   :func:`ipmcfab.dynamics.simulate.calibrate_alpha` gives it in one reference run while the
   model is linear in alpha; if a friction law makes it nonlinear, secant steps on the same
   reference simulator finish the job.
2. ``FITTED_STICTION_BAND_FRAC``: the nominal plant (no scatter, fresh, no noise) crawls at the
   measured 2.15 cm/min with that gait (Brent's method on the band).
3. ``FITTED_ALPHA_CHARGE_SCALE_C`` (C): that plant, running the gait again and again, is at
   0.5 / 2.15 of its first speed on its 40th run (Brent's method on log scale; C's scale follows
   at ``CAPACITANCE_TO_ALPHA_SCALE`` times it).

Run it after any change to the dynamics (friction law, electrical model, Table 1):

    python -m ipmcfab.dynamics.refit           # fit, print old -> new, rewrite calibration.py
    python -m ipmcfab.dynamics.refit --check   # fit and print only; exit 1 if a constant moved

It is a developer tool run from a source checkout (``pip install -e``): it rewrites the
constants' lines of ``ipmcfab/dynamics/calibration.py`` in place, so it is a module to run, not
an ``ipmcfab`` command that a user of an installed package would meet. About 20 s.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ipmcfab.dynamics import calibration
from ipmcfab.dynamics.chain import ChainModel, model_for_robot
from ipmcfab.dynamics.plant import PlantOptions, RobotPlant
from ipmcfab.dynamics.reference import simulate_reference
from ipmcfab.dynamics.simulate import calibrate_alpha
from ipmcfab.errors import SpecError
from ipmcfab.io import atomic_write_text

__all__ = [
    "Refit",
    "refit_alpha",
    "nominal_plant",
    "fixed_gait_speeds",
    "refit_stiction_band",
    "refit_wear_scale",
    "refit_all",
    "write_constants",
    "main",
]

#: Relative change below which a refitted constant counts as unchanged (``--check``). The fits
#: themselves are far tighter (``RTOL``); 1e-3 ignores the digits the stored lines round away.
CHANGED_RTOL = 1e-3
#: Relative tolerance of each fit.
RTOL = 1e-7
#: Solver tolerance of the reference runs of the alpha fit (as in ``calibrate_alpha``).
REFERENCE_RTOL = 1e-11
CALIBRATION_PATH = Path(calibration.__file__)


@dataclass(frozen=True)
class Refit:
    """One constant: its name in ``calibration.py``, stored and refitted value, and target."""

    name: str
    old: float
    new: float
    target: str

    @property
    def changed(self) -> bool:
        """Whether the refit moved it by more than :data:`CHANGED_RTOL`."""
        return abs(self.new / self.old - 1) > CHANGED_RTOL


def _paper_speed(alpha: float) -> float:
    model = model_for_robot("LBBL", alpha_n_per_c=alpha)
    phases = np.array(calibration.PAPER_LBBL_PHASES_DEG)
    return simulate_reference(model, phases, rtol=REFERENCE_RTOL).speed_cm_min


def refit_alpha(max_steps: int = 8) -> float:
    """alpha (N/C) giving the paper's 2.9 cm/min on the reference simulator.

    Raises:
        SpecError: the secant steps did not converge (the speed is not monotone in alpha).
    """
    target = calibration.PAPER_SPEED_CM_MIN
    a0 = calibrate_alpha(rtol=REFERENCE_RTOL)
    s0 = _paper_speed(a0)
    if abs(s0 / target - 1) < RTOL:
        return a0
    a1 = a0 * target / s0
    for _ in range(max_steps):
        s1 = _paper_speed(a1)
        if abs(s1 / target - 1) < RTOL:
            return a1
        a0, s0, a1 = a1, s1, a1 + (target - s1) * (a1 - a0) / (s1 - s0)
    raise SpecError(
        f"alpha did not converge to {target} cm/min in {max_steps} secant steps (last "
        f"{a1:.6g} N/C): check that the speed grows with alpha",
        field="alpha_n_per_c",
    )


def nominal_plant(alpha: float, **options: float) -> RobotPlant:
    """The LBBL plant without scatter or noise, at ``alpha``, with ``options`` changed."""
    model: ChainModel = model_for_robot("LBBL", alpha_n_per_c=alpha)
    settings = {"scatter_frac": 0.0, "speed_noise_cm_min": 0.0, **options}
    return RobotPlant(model, PlantOptions(**settings))


def fixed_gait_speeds(plant: RobotPlant, n_runs: int) -> list[float]:
    """Noise-free speeds (cm/min) of ``n_runs`` consecutive runs of the paper gait."""
    gait = np.array(calibration.PAPER_LBBL_PHASES_DEG)
    speeds = []
    for _ in range(n_runs):
        plant.run(gait)
        assert plant.last_run is not None
        speeds.append(float(plant.last_run.speed_cm_min))
    return speeds


def _bracket_up(fn, lo: float, hi: float, limit: float) -> float:  # type: ignore[no-untyped-def]
    """Grow ``hi`` (x2) until ``fn`` changes sign between ``lo`` and ``hi``."""
    f_lo = fn(lo)
    while np.sign(fn(hi)) == np.sign(f_lo):
        if hi >= limit:
            raise SpecError(
                f"no sign change of the fit's residual up to {limit:g}: the target is out of "
                "the model's reach",
                field="target",
            )
        hi = min(2 * hi, limit)
    return hi


def refit_stiction_band(alpha: float) -> float:
    """Band fraction at which the nominal plant crawls at 2.15 cm/min with the paper gait."""
    target = calibration.PAPER_MEASURED_SPEED_CM_MIN
    gait = np.array(calibration.PAPER_LBBL_PHASES_DEG)

    def residual(frac: float) -> float:
        plant = nominal_plant(alpha, stiction_band_frac=frac, degradation=False)
        return plant.expected_speed(gait) - target

    hi = _bracket_up(residual, 0.0, 1e-3, 0.1)
    return float(brentq(residual, 0.0, hi, rtol=RTOL))


def refit_wear_scale(alpha: float, band: float) -> float:
    """alpha's wear charge scale (C) that puts the 40th run at 0.5 / 2.15 of the first."""
    n = calibration.WEAR_TARGET_TRIAL

    def residual(log_scale: float) -> float:
        scale = math.exp(log_scale)
        plant = nominal_plant(
            alpha,
            stiction_band_frac=band,
            alpha_charge_scale_c=scale,
            capacitance_charge_scale_c=calibration.CAPACITANCE_TO_ALPHA_SCALE * scale,
        )
        speeds = fixed_gait_speeds(plant, n)
        return speeds[-1] / speeds[0] - calibration.WEAR_TARGET_RATIO

    lo, hi = math.log(1.0), math.log(1e4)
    if np.sign(residual(lo)) == np.sign(residual(hi)):
        raise SpecError(
            "no wear charge scale within 1-10^4 C gives the target ratio", field="target"
        )
    return math.exp(float(brentq(residual, lo, hi, xtol=RTOL)))


def refit_all() -> list[Refit]:
    """Refit the three constants in order; nothing is written."""
    alpha = refit_alpha()
    band = refit_stiction_band(alpha)
    scale = refit_wear_scale(alpha, band)
    return [
        Refit(
            "CALIBRATED_ALPHA",
            calibration.CALIBRATED_ALPHA,
            alpha,
            f"model LBBL, paper gait: {calibration.PAPER_SPEED_CM_MIN} cm/min",
        ),
        Refit(
            "FITTED_STICTION_BAND_FRAC",
            calibration.FITTED_STICTION_BAND_FRAC,
            band,
            f"nominal plant, paper gait: {calibration.PAPER_MEASURED_SPEED_CM_MIN} cm/min",
        ),
        Refit(
            "FITTED_ALPHA_CHARGE_SCALE_C",
            calibration.FITTED_ALPHA_CHARGE_SCALE_C,
            scale,
            f"run {calibration.WEAR_TARGET_TRIAL} / run 1 = {calibration.WEAR_TARGET_RATIO:.4f}",
        ),
    ]


def _format(value: float) -> str:
    """Eight significant digits, as the constants are stored."""
    return f"{value:.8g}"


def write_constants(refits: list[Refit], path: Path = CALIBRATION_PATH) -> Path:
    """Rewrite each ``NAME = value`` line of ``path`` (atomically); returns the path.

    Raises:
        SpecError: a constant's line is not found exactly once.
    """
    text = path.read_text(encoding="utf-8")
    for r in refits:
        pattern = re.compile(rf"^{r.name} = [^\n#]+$", re.MULTILINE)
        if len(pattern.findall(text)) != 1:
            raise SpecError(f"{path}: expected one line '{r.name} = ...'", field=r.name)
        text = pattern.sub(f"{r.name} = {_format(r.new)}", text)
    atomic_write_text(path, text)
    return path


def main(argv: list[str] | None = None) -> int:
    """Refit, print old -> new, and write (unless ``--check``); returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--check",
        action="store_true",
        help="only print; exit 1 if a constant moved by more than 0.1 %%",
    )
    args = parser.parse_args(argv)
    refits = refit_all()
    for r in refits:
        mark = "changed" if r.changed else "unchanged"
        print(f"{r.name}: {_format(r.old)} -> {_format(r.new)} ({mark}; target {r.target})")
    if args.check:
        return 1 if any(r.changed for r in refits) else 0
    path = write_constants(refits)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
