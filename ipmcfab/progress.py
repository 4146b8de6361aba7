"""The progress callback convention of long-running library functions.

A long function takes ``progress: ProgressCallback | None = None`` and calls it as
``progress(done, total, label)``. The library never prints; the CLI renders the callback as a
rich progress bar.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["ProgressCallback", "report"]

ProgressCallback = Callable[[int, int, str], None]


def report(progress: ProgressCallback | None, done: int, total: int, label: str = "") -> None:
    """Call ``progress`` if one was given."""
    if progress is not None:
        progress(done, total, label)
