"""A gait's speed band: the constants' uncertainty carried through the fast simulator.

An estimated robot's parameters are functions of the material constants
(``ipmcfab.estimate.bands``); their uncertainty (a calibration's covariance, else the
material's documented ranges) is drawn ``n`` times, each draw becomes a chain model (alpha the
drawn estimate's own with a calibration, else the model's), and the gait is simulated on every
draw. The band is the 5 % and 95 % quantiles of the speeds; the share of draws the Coulomb
balance (``grip.py``) says would crawl comes with it. Measured robots (Table 1) carry no
uncertainty here, so they have no band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ipmcfab.dynamics.chain import chain_model
from ipmcfab.dynamics.drive import DEFAULT_DRIVE, Drive
from ipmcfab.dynamics.grip import grip_check
from ipmcfab.dynamics.robot import LoadedRobot
from ipmcfab.dynamics.simulate import check_gaits, simulate_speeds
from ipmcfab.errors import SpecError

__all__ = ["SpeedBand", "speed_band", "N_SPEED_DRAWS"]

#: Draws of a speed band. assumption: each draw is one fast-simulator run of one gait (~10 ms
#: here: two grids, each solved twice); 200 draws put the 5 % quantile's sampling error near
#: 0.15 of a standard deviation in about 2 s.
N_SPEED_DRAWS = 200


@dataclass(frozen=True)
class SpeedBand:
    """The speeds of one gait over draws of the constants (cm/min).

    Attributes:
        low, median, high: the 5 %, 50 % and 95 % quantiles.
        n_draws: how many draws.
        crawl_fraction: the share of draws whose Coulomb balance says the design crawls.
        source: what was drawn (the calibration's provenance, or the material's ranges).
    """

    low: float
    median: float
    high: float
    n_draws: int
    crawl_fraction: float
    source: str

    def as_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return {
            "band_cm_min": [self.low, self.high],
            "median_cm_min": self.median,
            "n_draws": self.n_draws,
            "crawl_fraction": self.crawl_fraction,
            "source": self.source,
        }


def speed_band(
    robot: LoadedRobot,
    phases_deg: ArrayLike,
    drive: Drive = DEFAULT_DRIVE,
    n: int = N_SPEED_DRAWS,
    seed: int = 0,
) -> SpeedBand:
    """The 5-95 % speed band of one gait on an estimated robot (see the module docstring).

    Raises:
        SpecError: a robot with measured parameters (field ``calibration``: give one, or a
            robot with ``parameters = "estimate"``), or bad phases.
    """
    from ipmcfab.estimate.robot import robot_parameter_draws

    if robot.estimate is None:
        raise SpecError(
            f"{robot.name} uses measured parameters (Table 1), which carry no uncertainty "
            "here: give calibration (a file of ipmcfab calibrate) or a robot with "
            "parameters = 'estimate' for a speed band",
            field="calibration",
        )
    phases = check_gaits(robot.model, phases_deg, drive)
    if phases.shape[0] != 1:
        raise SpecError("phases_deg: a speed band is for one gait", field="phases_deg")
    base = robot.model
    speeds = np.empty(n)
    crawls = 0
    for i, (params, alpha) in enumerate(robot_parameter_draws(robot.estimate, n, seed)):
        model = chain_model(params, float(base.alpha_n_per_c[0]))
        if robot.calibration:
            model = model.with_alpha(np.asarray(alpha))
        model = model.replace(friction_coefficient=base.friction_coefficient)
        speeds[i] = simulate_speeds(model, phases, drive)[0]
        crawls += grip_check(model, drive).verdict == "crawls"
    low, median, high = np.quantile(speeds, [0.05, 0.5, 0.95])
    source = robot.calibration or "the material's documented ranges"
    return SpeedBand(float(low), float(median), float(high), n, crawls / n, source)
