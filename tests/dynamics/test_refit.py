"""The refit tool (ipmcfab/dynamics/refit.py): the stored fitted constants reproduce their
targets, and the tool rewrites exactly their lines."""

from __future__ import annotations

from pathlib import Path

import pytest

from ipmcfab.dynamics import calibration
from ipmcfab.dynamics.refit import (
    CALIBRATION_PATH,
    Refit,
    fixed_gait_speeds,
    main,
    nominal_plant,
    write_constants,
)
from ipmcfab.errors import SpecError


def test_fitted_stiction_band_gives_the_measured_speed() -> None:
    """Fitted to 2.15 cm/min: this checks the stored constant, it validates nothing."""
    plant = nominal_plant(calibration.CALIBRATED_ALPHA, degradation=False)
    speed = plant.expected_speed(list(calibration.PAPER_LBBL_PHASES_DEG))
    assert speed == pytest.approx(calibration.PAPER_MEASURED_SPEED_CM_MIN, abs=2e-3)


def test_fitted_wear_scale_gives_the_target_ratio() -> None:
    """Fitted to 0.5 / 2.15 on run 40: a check of the stored constant."""
    speeds = fixed_gait_speeds(
        nominal_plant(calibration.CALIBRATED_ALPHA), calibration.WEAR_TARGET_TRIAL
    )
    assert speeds[-1] / speeds[0] == pytest.approx(calibration.WEAR_TARGET_RATIO, abs=2e-3)


@pytest.mark.slow
def test_refit_finds_the_stored_constants(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--check"]) == 0
    out = capsys.readouterr().out
    for name in ("CALIBRATED_ALPHA", "FITTED_STICTION_BAND_FRAC", "FITTED_ALPHA_CHARGE_SCALE_C"):
        assert f"{name}:" in out and "(unchanged" in out


def test_write_constants_rewrites_only_their_lines(tmp_path: Path) -> None:
    copy = tmp_path / "calibration.py"
    original = CALIBRATION_PATH.read_text(encoding="utf-8")
    copy.write_text(original, encoding="utf-8")
    refits = [
        Refit("FITTED_STICTION_BAND_FRAC", calibration.FITTED_STICTION_BAND_FRAC, 0.00123, ""),
        Refit("CALIBRATED_ALPHA", calibration.CALIBRATED_ALPHA, 9.5, ""),
    ]
    write_constants(refits, copy)
    new = copy.read_text(encoding="utf-8").splitlines()
    old = original.splitlines()
    changed = [(a, b) for a, b in zip(old, new, strict=True) if a != b]
    assert sorted(b for _, b in changed) == [
        "CALIBRATED_ALPHA = 9.5",
        "FITTED_STICTION_BAND_FRAC = 0.00123",
    ]
    namespace: dict[str, object] = {}
    exec(compile(copy.read_text(encoding="utf-8"), str(copy), "exec"), namespace)
    assert namespace["CALIBRATED_ALPHA"] == 9.5
    with pytest.raises(SpecError, match="NOT_A_CONSTANT"):
        write_constants([Refit("NOT_A_CONSTANT", 1.0, 2.0, "")], copy)
    assert copy.read_text(encoding="utf-8").count("CALIBRATED_ALPHA = 9.5") == 1
