"""A plant that behaves like the paper's real robot: stiction, degradation, scatter, noise.

It is the chain model of ``chain.py`` simulated by ``stiction.py``, with four departures from
the ideal model, each seeded and configurable in :class:`PlantOptions`:

* **Stiction** on the legs (the paper blames it for 2.15 vs 2.9 cm/min): see ``stiction.py``.
  The band is a fraction of the bodies' force (:meth:`RobotPlant.stiction_force_n`); the
  fraction is fitted (``calibration.FITTED_STICTION_BAND_FRAC``) so that the nominal plant (no
  scatter, fresh actuators) crawls at the paper's measured 2.15 cm/min with its LBBL gait.
* **Degradation**: each actuator's alpha (bodies) and C (all) shrink with the wear charge it
  has passed, ``factor = floor + (1 - floor) exp(-Q / Q_scale)``, Q the integral of |current|
  summed over every run so far, weighted by ``(amplitude / 3 V) ** wear_voltage_exponent``.
  The scale is fitted (``calibration.FITTED_ALPHA_CHARGE_SCALE_C``) so that a fixed gait falls
  to 0.5 / 2.15 of its first speed on the 40th trial, like the paper's robot over its campaign
  (Conclusions, Fig. 9). ``plant_preset("harsh")`` wears ten times faster than the scales used
  before the fit (``"previous"``): below a quarter within 8 runs. Parameters are updated
  between runs, not within one.
* **Scatter** between nominally identical actuators: every R, C, alpha, k, b, node mass and
  node friction is multiplied by a log-normal factor drawn once when the plant is built (it is
  one physical robot). Its log-standard deviation per parameter is the spread between Table 1's
  nominally similar actuators (:data:`TABLE1_LOG_SD`), or one ``scatter_frac`` for all.
* **Measurement noise** on the speed, as a camera-tracked 60 s displacement would have.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field

from ipmcfab.dynamics.calibration import (
    CAPACITANCE_TO_ALPHA_SCALE,
    FITTED_ALPHA_CHARGE_SCALE_C,
    FITTED_STICTION_BAND_FRAC,
)
from ipmcfab.dynamics.chain import PHYSICAL_FIELDS, ChainModel
from ipmcfab.dynamics.drive import DEFAULT_AMPLITUDE_V, DEFAULT_DRIVE, Drive, check_memory
from ipmcfab.dynamics.simulate import check_gaits
from ipmcfab.dynamics.stiction import StictionRun, simulate_with_stiction, stiction_bytes
from ipmcfab.errors import SpecError
from ipmcfab.specs.base import Spec

__all__ = [
    "PlantOptions",
    "RobotPlant",
    "STICTION_REFERENCE_V",
    "TABLE1_LOG_SD",
    "scatter_model",
    "ALPHA_LOG_SD",
    "PLANT_PRESETS",
    "plant_preset",
    "wear_factor",
]

#: Voltage of the bodies' reference force that the stiction band is a fraction of (the paper's
#: 3 V drive), fixed so the band does not follow the gait's own amplitude.
STICTION_REFERENCE_V = DEFAULT_AMPLITUDE_V

FloatArray = NDArray[np.float64]

#: Part-to-part scatter of Table 1 (source: Carrico et al. 2019, Table 1, rows "Body-actuator
#: one/two" and "Leg-actuator one/two/three"): the sample standard deviation (ddof = 1) of the
#: natural log of each parameter over the nominally similar actuators, i.e. the log-normal
#: sigma (close to the coefficient of variation at these sizes). Keys: (ChainModel field, part),
#: part "body" or "leg" for per-actuator fields, "end" (m1) or "inner" (m2) for node masses.
#: Two bodies and three legs are few: each value is uncertain by about its own size (a chi
#: distribution with 1 or 2 degrees of freedom); ``tests/dynamics/test_plant.py`` recomputes
#: them from the shipped Table 1.
TABLE1_LOG_SD: dict[tuple[str, str], float] = {
    ("resistance_ohm", "body"): 0.438,  # 140, 260 ohm
    ("resistance_ohm", "leg"): 0.382,  # 100, 170, 210 ohm
    ("capacitance_f", "body"): 0.287,  # 16, 24 mF
    ("capacitance_f", "leg"): 0.039,  # 55, 56, 52 mF
    ("stiffness_n_per_m", "body"): 0.490,  # 1.30, 0.65 N/cm
    ("damping_n_s_per_m", "body"): 0.046,  # 59, 63 dyn s/cm
    ("node_friction_n_s_per_m", "body"): 0.013,  # c: 56, 57 dyn s/cm
    ("node_mass_kg", "end"): 0.109,  # m1: 1.4, 1.2 g
    ("node_mass_kg", "inner"): 0.252,  # m2: 1.0, 0.7 g
}
#: Scatter of alpha, which Table 1 does not measure. assumption: 0.1, the plant's earlier
#: uniform scatter (the paper: identical actuators behave "appreciably differently", ref. 31).
ALPHA_LOG_SD = 0.1


class PlantOptions(Spec):
    """Departures of the plant from the ideal model; the fitted defaults name their target."""

    stiction_band_frac: float = Field(
        default=FITTED_STICTION_BAND_FRAC,
        ge=0,
        le=0.1,
        description=(
            "Stiction band of a closed leg as a fraction of the bodies' reference force "
            "(mean alpha C x 3 V, as degraded). fitted: the nominal plant gives the paper's "
            "measured 2.15 cm/min with the paper's LBBL gait (calibration.py)."
        ),
    )
    stiction_open_frac: float = Field(
        default=0.2,
        ge=0,
        le=1,
        description=(
            "Band of an open leg as a fraction of the closed band. assumption: an open "
            "gripper still rests on the tube, with a fifth of its closed grip."
        ),
    )
    alpha_charge_scale_c: float = Field(
        default=FITTED_ALPHA_CHARGE_SCALE_C,
        gt=0,
        description=(
            "Wear charge (C) over which alpha decays by 1/e towards its floor. fitted: the "
            "paper gait, run 40 times, is at 0.5 / 2.15 of its first speed on the 40th run."
        ),
    )
    alpha_floor_frac: float = Field(
        default=0.1,
        ge=0,
        le=1,
        description="Fraction of alpha left when fully degraded (assumption).",
    )
    capacitance_charge_scale_c: float = Field(
        default=CAPACITANCE_TO_ALPHA_SCALE * FITTED_ALPHA_CHARGE_SCALE_C,
        gt=0,
        description=(
            "Wear charge (C) over which C decays by 1/e towards its floor: three times alpha's "
            "(assumption on the ratio; the scale follows the fitted alpha scale)."
        ),
    )
    capacitance_floor_frac: float = Field(
        default=0.3, ge=0, le=1, description="Fraction of C left when fully degraded."
    )
    wear_voltage_exponent: float = Field(
        default=1.0,
        ge=0,
        le=4,
        description=(
            "Wear charge = charge passed x (amplitude / 3 V) ** this. assumption: wear per "
            "coulomb grows with the drive voltage (the paper: degradation especially above "
            "the electrolysis voltage, Conclusions); 1 makes wear follow charge x voltage, an "
            "energy; 0 is wear by charge alone. At the paper's 3 V it changes nothing."
        ),
    )
    degradation: bool = Field(default=True, description="Degrade alpha and C with charge.")
    scatter_frac: float | None = Field(
        default=None,
        ge=0,
        le=1,
        description=(
            "Log-normal standard deviation of every actuator parameter; None (default) takes "
            "each parameter's spread between Table 1's similar actuators (TABLE1_LOG_SD; alpha, "
            "not in Table 1, ALPHA_LOG_SD); 0 is no scatter."
        ),
    )
    speed_noise_cm_min: float = Field(
        default=0.05,
        ge=0,
        description="Standard deviation of the measured speed (cm/min). assumption.",
    )
    step_s: float = Field(
        default=0.02,
        ge=1e-3,
        le=0.1,
        description=(
            "Simulation time step (s). assumption: at least 1 ms; the stiction model is "
            "leading order in 1/k, so steps finer than the chain's ~ms internal modes add "
            "nothing but work."
        ),
    )


#: Named plants. "paper": the defaults (wear fitted to the paper's campaign: the paper gait at
#: 0.233 of its first speed on the 40th run). "previous": the wear scales chosen by hand before
#: that fit (alpha 10 C, C 30 C), which on the current model leave the nominal plant's paper
#: gait at 0.32 of its first speed on run 40, gentler than the paper. "harsh": wear ten times
#: faster than "previous" (alpha 1 C, C 3 C), below a quarter of the first speed within 8 runs,
#: the little-left-to-track plant issue 20 describes. The scales of both are assumptions.
PLANT_PRESETS: dict[str, dict[str, float]] = {
    "paper": {},
    "previous": {"alpha_charge_scale_c": 10.0, "capacitance_charge_scale_c": 30.0},
    "harsh": {"alpha_charge_scale_c": 1.0, "capacitance_charge_scale_c": 3.0},
}


def plant_preset(name: str, **changes: object) -> PlantOptions:
    """The named :data:`PLANT_PRESETS` entry as :class:`PlantOptions`, with ``changes`` applied.

    Raises:
        SpecError: an unknown name (field ``preset``).
    """
    if name not in PLANT_PRESETS:
        raise SpecError(
            f"plant preset {name!r} is unknown: use one of {', '.join(PLANT_PRESETS)}",
            field="preset",
        )
    return PlantOptions(**{**PLANT_PRESETS[name], **changes})


def _log_sd(model: ChainModel, name: str, sigma: float | None) -> FloatArray:
    """(len of field,) log-normal sigma of each entry of ChainModel field ``name``."""
    size = getattr(model, name).shape[0]
    if sigma is not None:
        return np.full(size, float(sigma))
    if name == "alpha_n_per_c":
        return np.full(size, ALPHA_LOG_SD)
    if name in ("resistance_ohm", "capacitance_f"):
        n_b = model.n_bodies
        return np.array([TABLE1_LOG_SD[(name, "body" if i < n_b else "leg")] for i in range(size)])
    if name == "node_mass_kg":
        return np.array(
            [TABLE1_LOG_SD[(name, "end" if i in (0, size - 1) else "inner")] for i in range(size)]
        )
    return np.full(size, TABLE1_LOG_SD[(name, "body")])


def scatter_model(model: ChainModel, sigma: float | None, rng: np.random.Generator) -> ChainModel:
    """``model`` with every per-actuator parameter times an independent log-normal factor of
    log standard deviation ``sigma`` (None: each parameter's Table 1 spread, TABLE1_LOG_SD)."""
    if sigma == 0:
        return model
    changes = {}
    for name in PHYSICAL_FIELDS:
        values = getattr(model, name)
        changes[name] = values * np.exp(
            _log_sd(model, name, sigma) * rng.standard_normal(values.shape)
        )
    # The grip threshold follows the leg's own (scattered) capacitance.
    n_b = model.n_bodies
    changes["grip_capacitance_f"] = changes["capacitance_f"][n_b:]
    return model.replace(**changes)


def wear_factor(wear_charge_c: ArrayLike, floor: float, scale_c: float) -> FloatArray:
    """Factor left of a parameter after ``wear_charge_c`` coulombs of wear charge,
    ``floor + (1 - floor) exp(-Q / scale_c)``: 1 when fresh, decaying towards ``floor``."""
    q = np.asarray(wear_charge_c, dtype=float)
    return np.asarray(floor + (1 - floor) * np.exp(-q / scale_c), dtype=float)


class RobotPlant:
    """A simulated robot whose runs are noisy, sticky and degrade it (state across runs).

    Args:
        model: the nominal chain model (``chain_model`` / ``model_for_robot``).
        options: the plant's departures from the model.
        seed: seeds the scatter (drawn once) and the measurement noise.
    """

    def __init__(
        self, model: ChainModel, options: PlantOptions | None = None, seed: int = 0
    ) -> None:
        self.nominal_model = model
        self.options = options if options is not None else PlantOptions()
        self.seed = seed
        self.reset()

    def reset(self) -> None:
        """Back to fresh actuators and the seed's first noise draw (same robot, same scatter)."""
        rng = np.random.default_rng(self.seed)
        self._scattered = scatter_model(self.nominal_model, self.options.scatter_frac, rng)
        self._rng = rng
        #: (n_a,) wear charge so far (C): charge passed, weighted by the drive voltage.
        self.charge_passed_c = np.zeros(self.nominal_model.n_actuators)
        self.n_runs = 0
        self.last_run: StictionRun | None = None

    def degradation_factors(self) -> tuple[FloatArray, FloatArray]:
        """Current (alpha factor (n_b,), C factor (n_a,)) from the charge passed so far."""
        o = self.options
        if not o.degradation:
            return np.ones(self.nominal_model.n_bodies), np.ones(self.nominal_model.n_actuators)
        q = self.charge_passed_c
        n_b = self.nominal_model.n_bodies
        alpha = wear_factor(q[:n_b], o.alpha_floor_frac, o.alpha_charge_scale_c)
        cap = wear_factor(q, o.capacitance_floor_frac, o.capacitance_charge_scale_c)
        return alpha, cap

    @property
    def current_model(self) -> ChainModel:
        """The robot as it is now: scattered, then degraded (grip threshold stays put)."""
        alpha, cap = self.degradation_factors()
        base = self._scattered
        return base.replace(
            alpha_n_per_c=base.alpha_n_per_c * alpha, capacitance_f=base.capacitance_f * cap
        )

    def _simulate(self, phases_deg: ArrayLike, drive: Drive) -> StictionRun:
        model = self.current_model
        phases = check_gaits(model, phases_deg, drive)
        if phases.shape[0] != 1:
            raise SpecError(
                f"phases_deg: the plant runs one gait at a time, got {phases.shape[0]}",
                field="phases_deg",
            )
        n_bytes = stiction_bytes(model, drive.duration_s, self.options.step_s)
        check_memory(n_bytes, "the plant's run", "duration_s")
        return simulate_with_stiction(
            model,
            phases[0],
            drive.amplitudes(model.n_actuators),
            drive.frequency_hz,
            drive.duration_s,
            self.stiction_force_n(model),
            self.options.stiction_open_frac,
            self.options.step_s,
        )

    def wear_charge_c(self, run: StictionRun, drive: Drive) -> FloatArray:
        """(n_a,) wear charge of one run: charge passed x (amplitude / 3 V) ** exponent."""
        amplitude = drive.amplitudes(self.nominal_model.n_actuators)
        weight = (amplitude / STICTION_REFERENCE_V) ** self.options.wear_voltage_exponent
        return np.asarray(run.charge_passed_c * weight, dtype=float)

    def stiction_force_n(self, model: ChainModel | None = None) -> float:
        """The closed-leg stiction band (N): ``stiction_band_frac`` x mean(alpha C) x 3 V.

        Scaling the band with the bodies' (degraded) force keeps stiction slowing the robot by
        the same proportion as it wears: with a fixed band, a robot whose forces fell below it
        would stall outright, whereas the paper's worn robot still crawled at 0.5 cm/min.
        """
        model = model if model is not None else self.current_model
        n_b = model.n_bodies
        reference_force = np.mean(model.alpha_n_per_c * model.capacitance_f[:n_b])
        return float(self.options.stiction_band_frac * reference_force * STICTION_REFERENCE_V)

    def expected_speed(self, phases_deg: ArrayLike, drive: Drive = DEFAULT_DRIVE) -> float:
        """Noise-free speed (cm/min) of a gait on the plant as it is now; changes nothing."""
        return self._simulate(phases_deg, drive).speed_cm_min

    def run(self, phases_deg: ArrayLike, drive: Drive = DEFAULT_DRIVE) -> float:
        """Run one trial and return its measured speed (cm/min); the actuators degrade.

        Args:
            phases_deg: (n_actuators,) phases (deg), bodies then legs.
            drive: amplitude, frequency and length of the trial (default the paper's).
        """
        result = self._simulate(phases_deg, drive)
        self.last_run = result
        self.charge_passed_c = self.charge_passed_c + self.wear_charge_c(result, drive)
        self.n_runs += 1
        noise = self.options.speed_noise_cm_min * self._rng.standard_normal()
        return float(result.speed_cm_min + noise)
