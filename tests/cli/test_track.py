"""`ipmcfab track`: a synthetic video in, positions in mm out, speed over the trial."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ipmcfab.cli import app
from ipmcfab.measure.speed import read_positions_csv

cv2 = pytest.importorskip("cv2")
runner = CliRunner()


def write_video(path: Path, n_frames: int = 40, step_px: float = 2.5, fps: float = 10.0) -> None:
    """A 48x32 textured patch crawling right by ``step_px`` per frame on a plain background."""
    rng = np.random.default_rng(1)
    texture = cv2.resize(
        rng.integers(0, 256, (8, 12)).astype(np.uint8), (48, 32), interpolation=cv2.INTER_NEAREST
    ).astype(np.float32)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (240, 96))
    for k in range(n_frames):
        shift = np.float32([[1, 0, 20 + step_px * k], [0, 1, 30]])
        patch = cv2.warpAffine(texture, shift, (240, 96))
        mask = cv2.warpAffine(np.ones_like(texture), shift, (240, 96))
        image = np.clip(110 * (1 - mask) + patch * mask, 0, 255).astype(np.uint8)
        writer.write(cv2.cvtColor(image, cv2.COLOR_GRAY2BGR))
    writer.release()


def test_track_writes_positions_in_mm(tmp_path: Path) -> None:
    video, out = tmp_path / "trial.avi", tmp_path / "positions.csv"
    write_video(video)
    result = runner.invoke(
        app,
        [
            "track",
            str(video),
            "--roi",
            "22,32,44,28",
            "--scale-mm-per-px",
            "0.5",
            "-o",
            str(out),
            "--json",
        ],
    )
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    # 39 steps of 2.5 px at 0.5 mm/px = 48.75 mm in 3.9 s
    assert summary["displacement_mm"] == pytest.approx(48.75, rel=0.02)
    assert summary["duration_s"] == pytest.approx(3.9)
    series = read_positions_csv(out)
    assert series.time_s.size == 40
    np.testing.assert_allclose(np.diff(series.position_mm[:, 0]), 1.25, atol=0.1)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--roi", "1,2,3"], "--roi"),
        (["--roi", "0,0,500,10"], "does not fit"),
        (["--scale-mm-per-px", "0"], "scale"),
        (["--fps", "-1"], "--fps"),
        (["-o", "{d}/trial.avi/p.csv"], "cannot write"),
        # Once reported the error after writing p.csv.
        (["--trial-s", "-1"], "positive length"),
    ],
)
def test_track_bad_input(tmp_path: Path, extra: list[str], message: str) -> None:
    video = tmp_path / "trial.avi"
    write_video(video, n_frames=5)
    extra = [e.format(d=tmp_path) for e in extra]
    result = runner.invoke(app, ["track", str(video), "-o", str(tmp_path / "p.csv"), *extra])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ") and message in result.stderr
    assert not (tmp_path / "p.csv").exists()


def test_track_missing_video_and_missing_opencv(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    result = runner.invoke(app, ["track", str(tmp_path / "none.avi"), "-o", "p.csv"])
    assert result.exit_code == 2 and "no such video file" in result.stderr
    monkeypatch.setitem(sys.modules, "cv2", None)
    result = runner.invoke(app, ["track", str(tmp_path / "none.avi"), "-o", "p.csv"])
    assert result.exit_code == 2
    assert "pip install 'ipmcfab[track]'" in result.stderr
