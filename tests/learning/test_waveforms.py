"""Drive waveforms: the CSV carries one column per actuator with the suggested phases."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.waveforms import drive_waveforms, waveforms_csv

NAMES = ("body 1", "body 2", "leg 1", "leg 2")


def _fit_sinusoid(t: np.ndarray, v: np.ndarray, f: float) -> tuple[np.ndarray, np.ndarray]:
    """Least squares v = a sin(wt) + b cos(wt) per column -> amplitude, phase (deg)."""
    w = 2 * np.pi * f * t
    design = np.column_stack([np.sin(w), np.cos(w)])
    (a, b), *_ = np.linalg.lstsq(design, v, rcond=None)
    # A sin(wt + phi) = A cos(phi) sin(wt) + A sin(phi) cos(wt)
    return np.hypot(a, b), np.mod(np.rad2deg(np.arctan2(b, a)), 360.0)


def _circular_error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = np.mod(a - b, 360.0)
    return np.minimum(d, 360.0 - d)


@given(
    phases=st.lists(st.floats(0, 360, allow_nan=False), min_size=4, max_size=4),
    amplitude=st.floats(0.5, 5.0),
)
def test_csv_columns_fit_back_to_the_suggested_phases(
    phases: list[float], amplitude: float
) -> None:
    waves = drive_waveforms(phases, amplitude, 0.05, 60.0, 10.0, names=NAMES)
    text = waveforms_csv(waves)
    header = text.splitlines()[0].split(",")
    assert header == ["time_s", "body_1_v", "body_2_v", "leg_1_v", "leg_2_v"]
    table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert table.shape == (60 * 10 + 1, 5)
    fitted_amplitude, fitted_phase = _fit_sinusoid(table[:, 0], table[:, 1:], 0.05)
    np.testing.assert_allclose(fitted_amplitude, amplitude, rtol=1e-5)
    assert np.all(_circular_error(fitted_phase, np.asarray(phases)) < 1e-3)


def test_sample_times_and_rate() -> None:
    waves = drive_waveforms([0, 90], [3.0, 1.0], 0.05, 2.0, 10.0)
    np.testing.assert_allclose(waves.time_s, np.arange(21) / 10.0)
    assert waves.sample_rate_hz == pytest.approx(10.0)
    # At t = 0 a sine with phase 90 deg is at its crest; with phase 0 at zero.
    np.testing.assert_allclose(waves.voltage_v[0], [0.0, 1.0], atol=1e-12)
    assert waves.names == ("actuator_1", "actuator_2")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"phases_deg": [0, float("nan")]}, "finite"),
        ({"amplitude_v": -1.0}, ">= 0"),
        ({"frequency_hz": 0.0}, "frequency_hz"),
        ({"sample_rate_hz": 0.1}, "sample_rate_hz"),
        ({"names": ["a"]}, "names"),
    ],
)
def test_bad_input_is_a_clear_error(kwargs: dict[str, object], message: str) -> None:
    args: dict[str, object] = {
        "phases_deg": [0, 90],
        "amplitude_v": 3.0,
        "frequency_hz": 0.05,
        "duration_s": 60.0,
        "sample_rate_hz": 100.0,
    }
    args.update(kwargs)
    with pytest.raises(OptimizerError, match=message):
        drive_waveforms(**args)  # type: ignore[arg-type]
