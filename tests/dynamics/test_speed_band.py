"""A gait's speed band over the constants' uncertainty (ipmcfab/dynamics/speed_band.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ipmcfab.dynamics import PAPER_LBBL_PHASES_DEG, load_robot, simulate_speeds
from ipmcfab.dynamics.calibration import PAPER_SPEED_CM_MIN
from ipmcfab.dynamics.speed_band import speed_band
from ipmcfab.errors import SpecError
from ipmcfab.estimate.calibration_file import calibration_toml, load_calibration


def test_measured_robots_have_no_band() -> None:
    with pytest.raises(SpecError) as info:
        speed_band(load_robot("LBBL"), PAPER_LBBL_PHASES_DEG, n=4)
    assert info.value.field == "calibration"


def test_band_spreads_with_the_covariance(calibration_file: Path, tmp_path: Path) -> None:
    robot = load_robot("crawler-lbbl", calibration=calibration_file)
    point = float(simulate_speeds(robot.model, PAPER_LBBL_PHASES_DEG)[0])
    assert point == pytest.approx(PAPER_SPEED_CM_MIN, rel=2e-3)  # the calibration fitted this speed
    band = speed_band(robot, PAPER_LBBL_PHASES_DEG, n=60)
    assert band.low < band.median < band.high
    assert band.low < point < 1.02 * band.high
    assert band.crawl_fraction == 1.0
    # a hundredth of the covariance: at most a tenth of the spread (less where the speed's
    # curvature in the constants, which scales with the variance, widened the band)
    cal = load_calibration(calibration_file)
    tight = dataclasses.replace(
        cal, covariance=dataclasses.replace(cal.covariance, matrix=cal.covariance.matrix * 1e-2)
    )
    narrow_file = tmp_path / "tight.toml"
    narrow_file.write_text(calibration_toml(tight))
    narrow = speed_band(
        load_robot("crawler-lbbl", calibration=narrow_file), PAPER_LBBL_PHASES_DEG, n=60
    )
    ratio = (narrow.high - narrow.low) / (band.high - band.low)
    assert 0.005 < ratio < 0.12
    assert abs(narrow.median - point) < abs(band.median - point)
    assert np.isfinite([band.low, band.high]).all()


def test_lblbl_speed_held_out_from_lbbl_lies_in_its_band(calibration_file: Path) -> None:
    """The held-out prediction of issue 18: constants fitted on LBBL's parts and speed only
    (the shipped dataset holds LBLBL out), carried through the simulator over their draws.
    The paper's simulated 2.3 cm/min lies in the band, below the point (2.39): the paper's
    gait sits near the optimum of the nominal constants, so any departure of the actuators'
    time constants slows it, which a linearised band (calibrate's 2.34-2.44) cannot see."""
    from ipmcfab.dynamics import PAPER_LBLBL_PHASES_DEG

    robot = load_robot("crawler-lblbl", calibration=calibration_file)
    point = float(simulate_speeds(robot.model, PAPER_LBLBL_PHASES_DEG)[0])
    band = speed_band(robot, PAPER_LBLBL_PHASES_DEG, n=100)
    assert point == pytest.approx(2.39, abs=0.01)
    assert band.low < 2.3 < band.high
    assert band.high < 1.02 * point
