"""The append-only log and the writer lock: what a crash or a second writer can and cannot do."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ipmcfab.errors import CampaignError
from ipmcfab.measure.trial_log import DAMAGED_SUFFIX, append_record, read_log, writer_lock


def _append(path: Path, record: dict[str, object]) -> None:
    append_record(path, record, read_log(path))


def _records(n: int) -> list[dict[str, object]]:
    return [{"type": "trial", "trial": i, "speed_cm_min": i / 10} for i in range(n)]


def test_round_trip_in_order(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    for record in _records(5):
        _append(log, record)
    contents = read_log(log)
    assert list(contents.records) == _records(5)
    assert contents.problems == ()
    assert contents.valid_bytes == log.stat().st_size
    assert log.read_bytes().count(b"\n") == 5


def test_missing_log_is_empty(tmp_path: Path) -> None:
    assert read_log(tmp_path / "none.jsonl").records == ()


def test_a_write_cut_at_any_byte_loses_only_that_record(tmp_path: Path) -> None:
    """Every prefix of the last line (what a kill during write can leave) is reported and
    skipped; the next append sets it aside and the log continues cleanly."""
    log = tmp_path / "log.jsonl"
    for record in _records(3):
        _append(log, record)
    intact = log.read_bytes()
    last = (json.dumps({"type": "trial", "trial": 3, "speed_cm_min": 0.3}) + "\n").encode()
    for cut in range(1, len(last)):  # len(last) itself is a complete write
        log.write_bytes(intact + last[:cut])
        contents = read_log(log)
        assert list(contents.records) == _records(3), cut
        assert len(contents.problems) == 1
        assert "incomplete" in contents.problems[0] or "corrupt" in contents.problems[0]
        assert "3 records before it are kept" in contents.problems[0]
    _append(log, {"type": "trial", "trial": 3, "speed_cm_min": 0.3})
    healed = read_log(log)
    assert list(healed.records) == _records(4)
    assert healed.problems == ()
    assert (tmp_path / f"log.jsonl{DAMAGED_SUFFIX}").read_bytes().startswith(last[:1])


def test_corrupt_complete_last_line_is_skipped(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    for record in _records(2):
        _append(log, record)
    with log.open("ab") as handle:
        handle.write(b'{"no type": 1}\n')
    contents = read_log(log)
    assert list(contents.records) == _records(2)
    assert "line 3 is corrupt" in contents.problems[0]


def test_corrupt_line_before_the_last_is_refused(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    _append(log, _records(1)[0])
    with log.open("ab") as handle:
        handle.write(b"garbage\n")
    _raw = log.read_bytes() + (json.dumps(_records(2)[1]) + "\n").encode()
    log.write_bytes(_raw)
    with pytest.raises(CampaignError, match="line 2 is corrupt but is not the last line"):
        read_log(log)


def test_second_writer_is_refused_at_once(tmp_path: Path) -> None:
    with writer_lock(tmp_path):
        with pytest.raises(CampaignError, match=r"in use by another ipmcfab process \(pid \d+"):
            with writer_lock(tmp_path):
                pass  # pragma: no cover
    with writer_lock(tmp_path):  # released: the next writer gets it
        pass
