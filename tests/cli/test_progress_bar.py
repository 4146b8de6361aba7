"""The progress bar on a terminal: drawn from its updates, with no thread of its own."""

from __future__ import annotations

import io
import threading
from importlib import import_module

import pytest
from rich.console import Console

cli_app = import_module("ipmcfab.cli.app")  # the module: ipmcfab.cli.app is the Typer app


def test_a_drawn_bar_starts_no_thread(monkeypatch: pytest.MonkeyPatch) -> None:
    # A slice forks its planner only while no other Python thread runs (slicer/forks.py).
    screen = io.StringIO()
    monkeypatch.setattr(
        cli_app, "_stderr_console", lambda: Console(file=screen, force_terminal=True, width=80)
    )
    before, threads = threading.active_count(), []
    with cli_app.progress_bar("slicing") as update:
        for done in range(1, 6):
            update(done, 5, "planning paths")
            threads.append(threading.active_count())
    assert threads == [before] * 5
    assert "planning paths" in screen.getvalue()  # it was drawn
    assert "5/5" in screen.getvalue()  # the last update is always drawn
