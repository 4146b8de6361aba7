"""Run the GP's small linear algebra on one BLAS thread.

A GP here has at most a few hundred rows. On a busy two-core machine a multi-threaded
OpenBLAS spends far longer synchronising its threads than computing: measured, 93 s against
2 s for 24 BO evaluations at load 12, and about 60x slower in the tests. numpy cannot change
its thread count after import; threadpoolctl can, for the duration of a block.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

__all__ = ["one_blas_thread"]


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limit BLAS to one thread inside the ``with`` block."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
