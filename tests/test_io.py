"""Atomic writes leave no partial file or folder behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from ipmcfab.io import atomic_directory, atomic_write_text


def test_atomic_write_replaces_whole_file(tmp_path: Path) -> None:
    path = atomic_write_text(tmp_path / "a.txt", "one")
    atomic_write_text(path, "two")
    assert path.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_failed_directory_build_leaves_previous_output(tmp_path: Path) -> None:
    final = tmp_path / "out"
    with atomic_directory(final) as tmp:
        (tmp / "x").write_text("first")
    with pytest.raises(RuntimeError), atomic_directory(final) as tmp:
        (tmp / "x").write_text("partial")
        raise RuntimeError("boom")
    assert (final / "x").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_written_files_get_ordinary_permissions(tmp_path: Path) -> None:
    import os

    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "b.txt", "x")
        with atomic_directory(tmp_path / "d") as tmp:
            (tmp / "y").write_text("y")
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "d").stat().st_mode & 0o777 == 0o755
