"""`ipmcfab campaign ...`: the tour, bad input, and durability under kills, locks and crashes."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ipmcfab.cli import app
from ipmcfab.learning.campaign import suggest_trial
from ipmcfab.measure.trials import CampaignConfig, Direction, load_campaign

runner = CliRunner()


def invoke(*args: str) -> object:
    return runner.invoke(app, list(args))


def new(folder: Path, *extra: str) -> None:
    result = invoke("campaign", "new", str(folder), "--robot", "LBBL", "--seed", "1", *extra)
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]


class CheapOptimizer:
    """Seeded random gaits: the durability tests exercise the log, not the optimiser."""

    def __init__(self, config: CampaignConfig, direction: Direction) -> None:
        self.n = 0
        self.seed = config.seed

    def ask(self) -> np.ndarray:
        return np.random.default_rng([self.seed, self.n]).uniform(0, 360, 3)

    def tell(self, x: np.ndarray, y: float) -> None:
        self.n += 1


def test_tour_new_suggest_record_status_export(tmp_path: Path) -> None:
    folder = tmp_path / "run"
    new(folder)
    first = invoke("campaign", "suggest", str(folder), "--json", "--sample-rate-hz", "20")
    assert first.exit_code == 0, first.stderr  # type: ignore[attr-defined]
    suggestion = json.loads(first.stdout)  # type: ignore[attr-defined]
    assert suggestion["direction"] == "right" and suggestion["trial"] == 0
    assert suggestion["actuators"] == ["body 1", "body 2", "leg 1", "leg 2"]
    # The waveforms: one column per actuator, sinusoids with the suggested phases.
    csv_text = Path(suggestion["waveforms_csv"]).read_text()
    assert csv_text.splitlines()[0] == "time_s,body_1_v,body_2_v,leg_1_v,leg_2_v"
    table = np.loadtxt(io.StringIO(csv_text), delimiter=",", skiprows=1)
    assert table.shape == (60 * 20 + 1, 5)
    w = 2 * np.pi * 0.05 * table[:, 0]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([np.sin(w), np.cos(w)]), table[:, 1:], rcond=None)
    fitted = np.mod(np.rad2deg(np.arctan2(b, a)), 360)
    error = np.abs((fitted - np.array(suggestion["phases_deg"]) + 180) % 360 - 180)
    assert error.max() < 1e-3
    np.testing.assert_allclose(np.hypot(a, b), 3.0, rtol=1e-5)
    # Suggesting again before recording gives the same pending trial.
    again = json.loads(invoke("campaign", "suggest", str(folder), "--json").stdout)  # type: ignore[attr-defined]
    assert again["phases_deg"] == suggestion["phases_deg"]
    recorded = invoke("campaign", "record", str(folder), "--trial", "0", "--speed-cm-min", "0.6")
    assert recorded.exit_code == 0 and "recorded trial 0: 0.6 cm/min" in recorded.stdout  # type: ignore[attr-defined]
    nxt = json.loads(invoke("campaign", "suggest", str(folder), "--json").stdout)  # type: ignore[attr-defined]
    assert nxt["direction"] == "left" and nxt["position_mm"] == pytest.approx(6.0)
    plot = tmp_path / "status.png"
    status = invoke("campaign", "status", str(folder), "--plot", str(plot))
    assert status.exit_code == 0
    assert "best right: 0.6 cm/min at trial 0" in status.stdout  # type: ignore[attr-defined]
    assert "pending: trial 1 (left)" in status.stdout  # type: ignore[attr-defined]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    exported = json.loads(invoke("campaign", "export", str(folder), "--json").stdout)  # type: ignore[attr-defined]
    assert exported["n_trials"] == 1 and exported["trials"][0]["speed_cm_min"] == 0.6
    assert exported["best"]["right"]["trial"] == 0 and exported["best"]["left"] is None


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["campaign", "new", "{d}/x", "--robot", "LBBL", "--method", "sgd"], "--method"),
        (["campaign", "new", "{d}/x", "--robot", "LBBL", "--target", "known:abc"], "--target"),
        (["campaign", "new", "{d}/x", "--robot", "LBBL", "--trial-s", "-5"], "--trial-s"),
        (
            [
                "campaign",
                "new",
                "{d}/x",
                "--robot",
                "LBBL",
                "--method",
                "bo-residual",
                "--trial-s",
                "3600",
                "--frequency-hz",
                "10",
            ],
            "GiB",
        ),
        (
            ["campaign", "new", "{d}/x", "--robot", "LBBL", "--amplitude-v", "1e308"],
            "--amplitude-v",
        ),
        (["campaign", "new", "{d}/x", "--robot", "LBQL"], "robot"),
        (["campaign", "new", "{d}/x", "--robot", "LBBL", "--method", "pg", "--time-aware"], "time"),
        (["campaign", "new", "{d}/c", "--robot", "LBBL"], "not an empty folder"),
        (["campaign", "suggest", "{d}/none"], "no such campaign folder"),
        (["campaign", "suggest", "{d}/c", "--sample-rate-hz", "0"], "--sample-rate-hz"),
        (["campaign", "record", "{d}/c"], "exactly one"),
        (["campaign", "record", "{d}/c", "--speed-cm-min", "1"], "no pending trial"),
        # Once overflowed the displacement to inf: a JSON traceback.
        (["campaign", "record", "{d}/c", "--speed-cm-min", "1e308"], "beyond"),
        (["campaign", "record", "{d}/c", "--track", "{d}/none.csv"], "no such positions file"),
        (["campaign", "export", "{d}/c"], "--json"),
        (["campaign", "status", "{d}"], "not a campaign folder"),
        (
            ["campaign", "status", "{d}/c", "--plot", "{d}/c/campaign.json/s.png"],
            "only the campaign writes",
        ),
        (
            ["campaign", "export", "{d}/c", "--json", "-o", "{d}/c/log.jsonl/e.json"],
            "only the campaign writes",
        ),
        (
            ["campaign", "suggest", "{d}/c", "-o", "{d}/c/campaign.json/w.csv"],
            "only the campaign writes",
        ),
        (["campaign", "new", "{d}/c/campaign.json/new", "--robot", "LBBL"], "cannot create"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    new(tmp_path / "c")
    if "--sample-rate-hz" in args:
        invoke("campaign", "record", str(tmp_path / "c"), "--speed-cm-min", "1")
    result = invoke(*[a.format(d=tmp_path) for a in args])
    assert result.exit_code == 2, result.stdout  # type: ignore[attr-defined]
    lines = result.stderr.strip().splitlines()  # type: ignore[attr-defined]
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0]
    assert "Traceback" not in result.stderr  # type: ignore[attr-defined]


def test_second_writer_fails_cleanly_and_data_stay_intact(tmp_path: Path) -> None:
    folder = tmp_path / "c"
    new(folder, "--reference-every", "0")
    suggest_trial(folder, CheapOptimizer)
    invoke("campaign", "record", str(folder), "--speed-cm-min", "0.4")
    suggest_trial(folder, CheapOptimizer)
    log_before = (folder / "log.jsonl").read_bytes()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from pathlib import Path\n"
            "from ipmcfab.measure.trial_log import writer_lock\n"
            "with writer_lock(Path(sys.argv[1])):\n"
            "    print('locked', flush=True); time.sleep(60)\n",
            str(folder),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        for args in (["record", "--speed-cm-min", "0.5"], ["suggest"]):
            result = invoke("campaign", args[0], str(folder), *args[1:])
            assert result.exit_code == 2
            assert f"in use by another ipmcfab process (pid {holder.pid}" in result.stderr  # type: ignore[attr-defined]
        assert (folder / "log.jsonl").read_bytes() == log_before
    finally:
        holder.kill()
        holder.wait()
    # The holder is gone (killed: the kernel dropped its lock); the campaign carries on.
    result = invoke("campaign", "record", str(folder), "--speed-cm-min", "0.5")
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    assert [t.speed_cm_min for t in load_campaign(folder).trials] == [0.4, 0.5]


def test_truncated_last_line_is_reported_and_the_campaign_continues(tmp_path: Path) -> None:
    folder = tmp_path / "c"
    new(folder, "--reference-every", "0")
    for speed in (0.3, 0.9):
        suggest_trial(folder, CheapOptimizer)
        invoke("campaign", "record", str(folder), "--speed-cm-min", str(speed))
    with (folder / "log.jsonl").open("ab") as handle:
        handle.write(b'{"type": "trial", "trial": 2, "spe')  # a write cut short by a crash
    status = invoke("campaign", "status", str(folder))
    assert status.exit_code == 0
    assert "warning:" in status.stderr and "incomplete" in status.stderr  # type: ignore[attr-defined]
    assert "4 records before it are kept" in status.stderr  # type: ignore[attr-defined]
    assert "best right: 0.3 cm/min" in status.stdout or "best left: 0.9" in status.stdout  # type: ignore[attr-defined]
    suggest_trial(folder, CheapOptimizer)
    result = invoke("campaign", "record", str(folder), "--speed-cm-min", "1.1")
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    exported = json.loads(invoke("campaign", "export", str(folder), "--json").stdout)  # type: ignore[attr-defined]
    assert [t["speed_cm_min"] for t in exported["trials"]] == [0.3, 0.9, 1.1]
    assert exported["problems"] == []
    assert (folder / "log.jsonl.damaged").exists()


def _forked_cli(args: list[str], delay_s: float | None) -> tuple[bool, str]:
    """Run the real CLI in a forked child process; SIGKILL it after ``delay_s`` (None: never).

    Returns whether the kill landed before the child finished, and what the child printed.
    """
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: run `ipmcfab <args>` with stdout/stderr into the pipe
        code = 1
        try:
            os.close(read_fd)
            os.dup2(write_fd, 1)
            os.dup2(write_fd, 2)
            sys.stdout = sys.stderr = open(1, "w", buffering=1, closefd=False)  # noqa: SIM115
            try:
                app(args=args, prog_name="ipmcfab")
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            sys.stdout.flush()
        finally:
            os._exit(code)
    os.close(write_fd)
    if delay_s is not None:
        time.sleep(delay_s)
        os.kill(pid, signal.SIGKILL)
    _, status = os.waitpid(pid, 0)
    with os.fdopen(read_fd, "r") as pipe:
        output = pipe.read()
    return os.WIFSIGNALED(status), output


def test_killing_record_at_random_moments_never_loses_or_doubles_a_trial(tmp_path: Path) -> None:
    """About 25 SIGKILLs of `ipmcfab campaign record` at random moments of its run.

    A trial is acknowledged when the process printed its success line. The operator's retry
    (the same command with --trial) must then never record it twice, and every acknowledged
    trial must be in the campaign with its speed.
    """
    folder = tmp_path / "c"
    new(folder, "--reference-every", "0")
    rng = np.random.default_rng(7)
    # Calibrate the length of one record run (the kill window) on a throwaway campaign.
    scratch = tmp_path / "scratch"
    new(scratch, "--reference-every", "0")
    durations = []
    for _ in range(3):
        suggest_trial(scratch, CheapOptimizer)
        start = time.perf_counter()
        _forked_cli(["campaign", "record", str(scratch), "--speed-cm-min", "1"], None)
        durations.append(time.perf_counter() - start)
    run_s = float(np.median(durations[1:]))
    kills = landed_before_kill = 0
    acknowledged: dict[int, float] = {}
    speeds: list[float] = []
    # trials until enough kills have landed; on a loaded machine fewer land per trial
    while kills < 25 and len(speeds) < 120:
        i, speed = len(speeds), float(np.round(rng.uniform(-1, 2), 4))
        speeds.append(speed)
        suggest_trial(folder, CheapOptimizer)
        args = ["campaign", "record", str(folder), "--trial", str(i), "--speed-cm-min", str(speed)]
        for attempt in range(8):
            delay = None if attempt >= 5 else float(rng.uniform(0.0, run_s))
            killed, output = _forked_cli(args, delay)
            if killed:
                kills += 1
                if len(load_campaign(folder).trials) > i:
                    landed_before_kill += 1  # written and fsynced, but never acknowledged
                continue
            assert f"recorded trial {i}:" in output, output
            acknowledged[i] = float(speed)
            break
    state = load_campaign(folder)
    assert kills >= 25
    assert [t.index for t in state.trials] == list(range(len(speeds)))
    assert {t.index: t.speed_cm_min for t in state.trials} == acknowledged
    records = [json.loads(line) for line in (folder / "log.jsonl").read_text().splitlines()]
    assert sum(r["type"] == "trial" for r in records) == len(speeds)  # none twice
    print(f"{kills} kills, {landed_before_kill} after the write but before the acknowledgement")


def test_killing_an_exec_record_process(tmp_path: Path) -> None:
    """The same with a freshly started `ipmcfab` interpreter (one kill: each start is slow)."""
    folder = tmp_path / "c"
    new(folder, "--reference-every", "0")
    command = [sys.executable, "-c", "from ipmcfab.cli import main; main()", "campaign", "record"]
    args = [str(folder), "--trial", "0", "--speed-cm-min", "0.25"]
    suggest_trial(folder, CheapOptimizer)
    process = subprocess.Popen([*command, *args], stdout=subprocess.PIPE, text=True)
    time.sleep(float(np.random.default_rng(3).uniform(0.2, 1.5)))
    process.send_signal(signal.SIGKILL)
    output, _ = process.communicate()
    if process.returncode != 0:  # killed before its acknowledgement: the operator retries
        retry = subprocess.run([*command, *args], capture_output=True, text=True, check=True)
        output = retry.stdout
    assert "recorded trial 0: 0.25 cm/min" in output
    assert [t.speed_cm_min for t in load_campaign(folder).trials] == [0.25]


def test_a_suggestion_too_big_to_write_leaves_the_campaign_untouched(tmp_path: Path) -> None:
    """Once appended the suggestion to the log, then died allocating 10.7 GiB."""
    folder = tmp_path / "c"
    created = invoke("campaign", "new", str(folder), "--robot", "LBBL", "--trial-s", "3600")
    assert created.exit_code == 0, created.stderr  # type: ignore[attr-defined]
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    result = invoke("campaign", "suggest", str(folder), "--sample-rate-hz", "100000")
    assert result.exit_code == 2  # type: ignore[attr-defined]
    lines = result.stderr.strip().splitlines()  # type: ignore[attr-defined]
    assert len(lines) == 1 and "--sample-rate-hz" in lines[0] and "GiB" in lines[0]
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_a_deleted_log_does_not_restart_the_campaign(tmp_path: Path) -> None:
    folder = tmp_path / "c"
    new(folder)
    (folder / "log.jsonl").unlink()
    for command in ("suggest", "status"):
        result = invoke("campaign", command, str(folder))
        assert result.exit_code == 2  # type: ignore[attr-defined]
        assert "log.jsonl: missing" in result.stderr  # type: ignore[attr-defined]
    assert not (folder / "log.jsonl").exists()
