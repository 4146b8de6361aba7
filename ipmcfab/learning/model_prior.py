"""A model prior that survives a wrong model: the robot's model with stiction, as a GP's mean.

The dynamics model's own speed is a poor prior for the robot, and not only by a factor: on the
simulated plant (``dynamics.RobotPlant``, robot seed 0, the earlier plant with a 10 % scatter)
the model's best gait scores 51 % of the plant's best, and a model that knew the plant's
actuator scatter exactly but not its stiction would still score 52 %; the model with stiction
and nominal parameters scores 76 % (``benchmarks/learning.py``, part plant). What moves the
best gait is the legs' stiction, which the viscous model lacks, and the best gaits sit beside
stick-slip cliffs, so the model's speed must be used smoothed, not point by point.

:func:`model_prior` therefore simulates the robot's model **with stiction** (the dynamics
package's stiction law and its calibrated band, ``PlantOptions``' default; degradation and
noise off) on a Sobol design of gaits, each on its own draw of the actuator parameters from a
log-normal scatter band (by default 10 % on every parameter, :data:`PRIOR_SCATTER_FRAC`,
narrower than the plant's Table 1 spread; the GP's noise term absorbs the draws, so its mean
is the speed expected over the band), and fits a GP to the results
(:func:`~ipmcfab.learning.transfer.fit_simulation_prior`): its posterior mean is a smooth
prior mean ``m(x)`` that the optimiser then uses as ``a m(x) + b`` with ``a`` and ``b``
learned (so a model whose alpha is off by 10x, which scales every speed by 0.1 with stiction
as with the viscous model, is as good a prior). The prior never sees the robot it is used on:
only the nominal model, the stated bands and the drive.

Building a prior costs about 8-10 s of CPU (3 s simulating 512 gaits with stiction, the rest
fitting), once per source (cached by contents, so an equal copy of a source reuses it).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from ipmcfab.dynamics import DEFAULT_DRIVE, ChainModel, Drive, PlantOptions, RobotPlant
from ipmcfab.dynamics.plant import scatter_model
from ipmcfab.errors import OptimizerError
from ipmcfab.learning.gp import MeanFunction
from ipmcfab.learning.objective import full_phases
from ipmcfab.learning.transfer import SimulationPrior, fit_simulation_prior

__all__ = [
    "ModelSource",
    "model_prior",
    "prior_means",
    "prior_speeds",
    "MODEL_PRIOR_RESIDUAL_VARIANCE",
    "N_PRIOR_GAITS",
    "PRIOR_BAND_FACTORS",
    "PRIOR_SCATTER_FRAC",
]

FloatArray = NDArray[np.float64]

#: Simulated gaits behind a model prior. assumption: 512 gaits cost about 3 s of CPU with
#: stiction (60 s trials) and 6-7 s to fit, once per optimiser; measured in
#: benchmarks/learning.py (part plant).
N_PRIOR_GAITS = 512
#: The residual variance (``BayesianOptimizer(residual_variance=...)``) a model prior is used
#: with: the smoothed model with stiction leaves more unexplained than the optimiser's default
#: 0.1 assumes. assumption: 0.5 measured better than 0.1 on the plant (robot 4 of
#: benchmarks/learning.py, part plant: 7 evaluations to 95 %, 8/10, against 19.5, 6/10; the
#: first trial, and so robots 0, 3 and 5, unchanged).
MODEL_PRIOR_RESIDUAL_VARIANCE = 0.5
#: The stiction bands a model prior chooses among, as factors of the calibrated band.
#: assumption: measured in benchmarks/learning.py (part plant).
PRIOR_BAND_FACTORS: tuple[float, ...] = (1.0,)
#: Log-normal spread of the actuator parameters the prior averages over. assumption, chosen on
#: benchmarks/learning.py part plant (the plant with Table 1's spread, its first 6 robots that
#: crawl, 0, 3, 4, 5, 7, 8; alpha / 10; rule fixed before the last two robots ran: the lower
#: pooled median evaluations to 95 %, runs that never reach it counted as 21): a 10 % band on
#: every parameter, pooled median 1 [IQR 1, 1], 50/60 reached within 20, against Table 1's
#: own spread (the plant's, ``PlantOptions().scatter_frac`` None) at 4.5 [3, 11], 60/60.
#: Averaging over Table 1's much wider spread blurs the stiction cliffs the best gaits sit
#: beside, so its first trial scores 71-78 % where the 10 % band's scores 98 % (robots 0, 3);
#: the price is robot 3, where the 10 % band's prior never reaches 95 % in 20 trials (0/10)
#: and Table 1's does at 13 (10/10).
PRIOR_SCATTER_FRAC: float | None = 0.1


@dataclass(frozen=True, eq=False)
class ModelSource:
    """What a model prior is built from: the nominal model, the drive and the stated bands.

    Attributes:
        model: the robot's nominal chain model (its alpha may be wrong by a factor).
        drive: the drive of every trial (amplitude, frequency, length).
        sign: +1 for speeds along the robot's front, -1 for the other way.
        stiction_band_frac: the legs' stiction band (``PlantOptions``' field of that name);
            default the dynamics package's calibrated value.
        scatter_frac: log-normal spread of every actuator parameter each simulated gait draws
            from (0: the nominal model; None: each parameter's Table 1 spread, as the plant).
        n_gaits: simulated gaits.
        seed: seeds the design and the parameter draws.
        band_factors: the family of stiction bands, as factors of ``stiction_band_frac``,
            whose priors the optimiser chooses among by their fit to the trials.
    """

    model: ChainModel
    drive: Drive = DEFAULT_DRIVE
    sign: float = 1.0
    stiction_band_frac: float = PlantOptions().stiction_band_frac
    scatter_frac: float | None = PRIOR_SCATTER_FRAC
    n_gaits: int = N_PRIOR_GAITS
    seed: int = 0
    band_factors: tuple[float, ...] = PRIOR_BAND_FACTORS

    def __post_init__(self) -> None:
        if self.sign not in (1.0, -1.0):
            raise OptimizerError(f"sign must be +1 or -1, got {self.sign}", field="sign")
        if not 2 <= self.n_gaits <= 4096:
            raise OptimizerError(
                f"n_gaits must be within 2-4096, got {self.n_gaits}", field="n_gaits"
            )
        if not self.band_factors or not all(0 <= f <= 10 for f in self.band_factors):
            raise OptimizerError(
                f"band_factors must be one or more factors within 0-10, got {self.band_factors}",
                field="band_factors",
            )
        if self.scatter_frac is not None and not 0 <= self.scatter_frac <= 1:
            raise OptimizerError(
                f"scatter_frac must be within 0-1, got {self.scatter_frac}", field="scatter_frac"
            )


def prior_speeds(source: ModelSource, free_deg: FloatArray) -> FloatArray:
    """Speeds (n,) (cm/min, signed by ``source.sign``) of free phases (n, d) on the model with
    stiction, each gait on its own parameter draw unless ``source.scatter_frac`` is 0."""
    options = PlantOptions(
        stiction_band_frac=source.stiction_band_frac,
        degradation=False,
        scatter_frac=0.0,
        speed_noise_cm_min=0.0,
    )
    rng = np.random.default_rng([source.seed, 7])
    nominal = RobotPlant(source.model, options)
    speeds = []
    for phases in full_phases(free_deg):
        robot = nominal
        if source.scatter_frac != 0:
            robot = RobotPlant(scatter_model(source.model, source.scatter_frac, rng), options)
        speeds.append(robot.expected_speed(phases, source.drive))
    return source.sign * np.array(speeds)


def _fingerprint(value: object) -> object:
    """A hashable stand-in for ``value`` that is equal for equal contents: a dataclass by its
    fields, an array by its dtype, shape and bytes (``ModelSource`` and ``ChainModel`` compare
    by identity, so an equal copy would miss a cache keyed on the object)."""
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            type(value).__qualname__,
            tuple(_fingerprint(getattr(value, f.name)) for f in dataclasses.fields(value)),
        )
    if isinstance(value, tuple):
        return tuple(_fingerprint(v) for v in value)
    return value


class _SourceKey:
    """A cache key for a source: hashed and compared by :func:`_fingerprint`."""

    def __init__(self, source: ModelSource) -> None:
        self.source = source
        self.fingerprint = _fingerprint(source)

    def __hash__(self) -> int:
        return hash(self.fingerprint)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _SourceKey) and self.fingerprint == other.fingerprint


@functools.lru_cache(maxsize=8)
def _cached_prior(key: _SourceKey) -> SimulationPrior:
    source = key.source
    d = source.model.n_actuators - 1
    if d < 1:
        raise OptimizerError("a model prior needs at least one free phase", field="model")
    design = 360.0 * qmc.Sobol(d, scramble=True, seed=source.seed).random(source.n_gaits)
    speeds = prior_speeds(source, design)
    return fit_simulation_prior(design, speeds, [(0.0, 360.0)] * d, [True] * d, seed=source.seed)


def model_prior(source: ModelSource) -> SimulationPrior:
    """The GP fitted to the model with stiction on a Sobol design (cached per source contents:
    an equal source, e.g. a fresh ``ModelSource`` of an equal model, reuses the prior).

    Use ``model_prior(source).mean`` as a :class:`~ipmcfab.learning.BayesianOptimizer`'s
    ``prior_mean`` (the optimiser learns its scale and offset).
    """
    return _cached_prior(_SourceKey(source))


def prior_means(source: ModelSource) -> list[MeanFunction]:
    """The family of prior means, one per stiction band of ``source.band_factors`` (the
    optimiser's ``prior_mean``: it keeps the one that fits the trials best)."""
    return [
        model_prior(
            dataclasses.replace(
                source,
                stiction_band_frac=source.stiction_band_frac * factor,
                band_factors=(1.0,),
            )
        ).mean
        for factor in source.band_factors
    ]
