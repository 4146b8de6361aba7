"""Shared test configuration: hypothesis profiles, and a calibration file.

``quick`` (default locally) keeps property tests fast; ``ci`` (chosen when CI=true, or with
HYPOTHESIS_PROFILE=ci) runs more examples. Both derandomise, so a failure is reproducible and
hypothesis prints the failing example and the seed to reproduce it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "quick",
    max_examples=15,
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
_default = "ci" if os.environ.get("CI") == "true" else "quick"
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", _default))


@pytest.fixture(scope="session")
def calibration_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``ipmcfab calibrate -o cal.toml`` on the shipped Table 1 dataset (fits LBBL), shared by
    the commands that take --calibration and the speed band's tests."""
    from ipmcfab.cli.calibrate import dynamics_speed
    from ipmcfab.estimate.calibrate import DEFAULT_DATASET, calibrate, load_dataset
    from ipmcfab.estimate.calibration_file import calibration_toml

    result = calibrate(load_dataset(DEFAULT_DATASET), speed_model=dynamics_speed)
    path = tmp_path_factory.mktemp("calibration") / "cal.toml"
    path.write_text(calibration_toml(result.calibration))
    return path
