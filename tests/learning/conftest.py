"""Learning tests run their small linear algebra on one BLAS thread.

A GP's matrices are at most a few hundred rows; on a shared 2-core machine a multi-threaded
OpenBLAS spends far longer synchronising its threads than computing (measured 60x slower).
threadpoolctl comes with the benchmark extras; without it the tests still run, just slower.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest


@pytest.fixture(autouse=True)
def _one_blas_thread() -> Iterator[None]:
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield
