"""A calibration file of the shipped dataset, shared by the commands that take --calibration."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def calibration_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``ipmcfab calibrate -o cal.toml`` on the shipped Table 1 dataset (fits LBBL)."""
    from ipmcfab.cli.calibrate import dynamics_speed
    from ipmcfab.estimate.calibrate import DEFAULT_DATASET, calibrate, load_dataset
    from ipmcfab.estimate.calibration_file import calibration_toml

    result = calibrate(load_dataset(DEFAULT_DATASET), speed_model=dynamics_speed)
    path = tmp_path_factory.mktemp("calibration") / "cal.toml"
    path.write_text(calibration_toml(result.calibration))
    return path
